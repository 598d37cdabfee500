"""Every threshold of the diagnosis in one place, each with its reason and where it was set.

J is the mean square of the gap's features in units of their replicate scatter (about 1 for
two rides that differ only in noise); a "floor" is J (or G) of such a null pair. Shrinks are
shares of the excess over the floor (`cosim.gap.metric.shrink`). Where a value was moved to
turn a case of the benchmark, the case and the seed are named: those are development seeds
(1639422924, 20261214); a figure from them is not a benchmark figure. `docs/diagnosis.md`
tells the steps these thresholds belong to.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Thresholds:
    # -- the probes and the shortlist ------------------------------------------------------
    probe: float = 0.25
    """The probe severity: this share of the way from neutral to the upper bound. Large
    enough that a probe's change of the features stands above their scatter for every
    observable effect at its catalogue bounds, small enough to stay in the linear range of
    most (a mode moved by a quarter of its frequency is not: the fit handles that)."""
    shortlist: int = 3
    """Effects fitted after screening, the best predicted first: a fit costs 2-6 runs, and
    the budget (40) holds three after 14 nominal and about 17 screening runs."""
    shortlist_shrink: float = 0.15
    """A screened effect is fitted only if its linear prediction closes this share of the
    excess J: below it no benchmark cause was ever named (seed 1639422924). An effect of
    one parameter whose gap lies across neutral is probed on that side too only where the
    first probe's prediction from there reaches it (a run for an effect not fitted anyway
    gains nothing: two such probes of effects the rides do not see cost the CI slot case
    its fit at the budget)."""
    flip_gain: float = 0.2
    """A second, sign-flipped probe for effects of two or more signed parameters where the
    first probe with every feature's sign free would predict this much more shrink: a
    tilt of opposite signs in x and y was predicted at 2 % with one probe, 95 % with both."""

    # -- significance ---------------------------------------------------------------------
    significant: float = 1.3
    """G below this multiple of its floor (fitting and held out, and no feature beyond
    max_z): no significant gap. Set with the first diagnosis (787bab0) as a margin over
    the replicas' own G; no false-alarm rate was measured for it."""
    false_alarm: float = 0.001
    """... or a group of features (`significance`: a recording, a channel, a channel's
    phase, a measure across phases) beyond its null, S ~ c chi2(nu), at p below this over
    the number of groups: a null recording passes one time in a thousand at most, the rate
    the benchmark's truth-side observability asks of an effect (p < 0.001)."""
    max_z: float = 6.0
    """A single feature this many replicate scatters off is a gap by itself: with about
    200 features a Gaussian null exceeds 6 sd with a probability of 4e-7."""

    # -- naming a cause -------------------------------------------------------------------
    min_shrink: float = 0.4
    """The shrink of J (fitted and held out) a cause must reach to be named: below it the
    cause leaves most of the gap unexplained. Set with the first diagnosis (f1796c5), not
    moved since."""
    left_z: float = 6.5
    """A named cause leaves no held-out feature it moves this many scatters off (where it
    acts but does not explain) ... Set to turn leave-one-out case 13 (seed 1639422924) from
    the supply ripple to unexplained (its left feature at 6.6): a development value."""
    strong_shrink: float = 0.9
    """... unless it closes this share of the held-out gap (then the verdict says what it
    leaves). Raised from 0.6 for the door-panel case (30, seed 1639422924: a flat roller
    closed 0.8 of a mode outside the catalogue): a development value."""
    confused: float = 0.15
    """Confusable effects (the catalogue's relation) whose held-out shrinks differ by less
    are named together ("A or B"): the held-out rides cannot tell them apart. Set with the
    first diagnosis (f1796c5); the seed spread of a held-out shrink was not measured."""
    separated: float = 25.0
    """... unless their held-out chi-square differs by more: 25 = 5 sd of one feature."""

    # -- pairs ----------------------------------------------------------------------------
    pair_closes: float = 1.0
    """A second effect must be predicted to close this many floors of J of what the best
    leaves: less is within a null pair's own J (one floor)."""
    pair_share: float = 0.25
    """... and this share of what the best leaves (predicted, and, once fitted jointly,
    reached): less is a refinement of the first effect's fit, not a second cause.
    Set with 8f86404 on seed 1639422924 (supply + tilt found): a development value."""
    pair_after: int = 2
    """The pair is sought once this many of the shortlist are fitted, before the rest: a
    third fit (the supply ripple's confusable twin, the slot ripple) took the runs that the
    pair supply ripple + sensor tilt needed for its joint fit (seed 777, case 35: a
    development seed). Two: the best single fit is nearly always among the first two
    predicted (the shortlist is in the order of its predicted shrink)."""
    pair_beats: float = 0.1
    """A pair is named only if its held-out shrink beats its first effect's alone by this
    (the simpler explanation wins a tie). Set with 1956461 on seed 1639422924."""

    # -- the fit --------------------------------------------------------------------------
    fit_steps: int = 4
    """Runs per fit at most (parabolic or Broyden steps): the budget's share for a fit."""
    fit_steps_each: int = 2
    """Runs refining each parameter after a fit along the probe direction."""
    stop_chi2: float = 0.25
    """A step predicted to gain less chi-square (in units of the excess J the fit leaves)
    is not run: a move of half an sd of one parameter gains a quarter."""
    stop_joint: float = 1.0
    """... a joint fit's (it starts from fits made alone): one sd of one parameter."""
    level_off: float = 1e-6
    """A level (one-sided from neutral) below this share of its probe counts as off: its
    steps are linear there, in ln a above."""
    ln_step_floor: float = -3.0
    """A level's step in ln a goes down by at most this (a factor e^3 = 20 a step): further
    is the level switched off, which the linear coordinate reaches."""
    live: float = 1e-9
    """A parameter whose Jacobian column carries less than this share of the whitened
    residual moves no feature: it stays where it started."""

    # -- replicas and the budget ----------------------------------------------------------
    replicas: int = 2
    """Noise replicas per recording (other noise seeds), and the tolerance draws the named
    cause's sd runs with its effect in: each costs a run per recording; the noise scatter
    is pooled over a feature kind's phases and bands, so two give many samples of it."""
    tolerance_draws: int = 4
    """Tolerance draws per recording for the features' tolerance scatter (each parameter
    one sd up or down, `nominal.sign_design`): a feature's tolerance variance is the mean
    square of its changes, and two parameters that move one feature add a cross term
    unless their signs are orthogonal over the draws. Two random draws gave every case
    (one seed, so one draw) the car's three masses aligned, 35 kg of imbalance where their
    tolerances give 14 kg in quadrature: a counterweight 13 % heavy stood at 3.3 sd (5.4
    with these draws). Four designed draws cancel 12 of the 28 cross terms of 8 parameters
    and count the rest at half: for a feature three parameters move, the RMS error of its
    tolerance variance is 0.34, against 0.46 with four random draws and 0.63 with two
    (tests/test_significance.py). Each draw costs a run per recording."""
    budget: int = 40
    """Simulations a diagnosis takes at most: fits stop where the runs that must follow
    (held out, the sd) would not fit; the named cause's fit goes on with what is left."""
    min_scatter: dict = field(default_factory=lambda: {"rms": 0.005, "mean": 0.1,
                                                        "motor_torque": 0.08,
                                                        "motor_torque/order": 0.01})
    """The least scatter a feature kind is given (keyed "channel/measure", a channel or a
    measure): 0.5 % of a kinematic channel's RMS, but 8 % of the motor torque's (friction
    and losses the model lacks, the drive's torque estimate: a few % of the peak torque,
    and a ride's RMS torque is a fraction of it) except at the sheave's order (1 %, as
    `default_scatter`: what the model lacks there is not locked to the sheave's angle), 1
    mg of a standstill mean (in its 10 mg units), 1 % of a band RMS or p2p
    (`default_scatter`): two replicas may agree by chance on one feature."""
    default_scatter: float = 0.01
    """The least scatter of a feature kind `min_scatter` does not name (a band RMS, a p2p:
    logs of levels, so 1 %)."""

    # -- failures -------------------------------------------------------------------------
    max_failed: float = 0.25
    """The share of a diagnosis' simulations that may fail (a probe outside what the model
    can run is not a candidate) before the diagnosis stops as failed: beyond a quarter the
    screening has lost too many effects to rank them."""


THRESHOLDS = Thresholds()

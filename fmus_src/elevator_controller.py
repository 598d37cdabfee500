"""Motion controller: floor request -> jerk-limited S-curve -> torque demand, brake sequence.

Speed control: v_cmd = v_ref + k_x (x_ref - x); T = T_static + J_eq a_ref / G
+ Kp e + Ki int(e), e = v_cmd - v, with v = G * sheave speed (G = r / roping) and the
gains set from the speed-loop bandwidth: Kp = 2 pi f_b J_eq / G, Ki = Kp 2 pi f_b / 4.
T_static is the rope-side imbalance the controller expects at the car's position: car and
load, counterweight, ropes, travelling cable and compensation chain (thesis 2.3.2, 3.2).
The demand is limited to +-torque_max (the normalisation to the drive's range).

Sequence: idle until t_call; lift the brakes and hold the car with torque for
brake_lift_time; run the profile; level on position until within tolerance for
settle_time; drop the brakes and hold the torque for brake_drop_time, then ramp it to zero.
"""

from __future__ import annotations

import math

from elevator_fmu_kit import CosimSlave

IDLE, LIFT, MOVE, LEVEL, DROP, DONE = range(6)


def _phases(v: float, a: float, j: float, jf: float) -> list[tuple[float, float]]:
    """Phases (duration, jerk) of an up move reaching v, with the final jerk jf; a is lowered
    where v is too small to reach it with the jerks available."""
    a = min(a, math.sqrt(v * j), math.sqrt(2 * v / (1 / j + 1 / jf)))
    ta = max(v / a - a / j, 0.0)  # accelerating: jerk-in j, constant a, jerk-out j
    td = max((v - a * a / (2 * j) - a * a / (2 * jf)) / a, 0.0)  # decelerating: j, a, jf
    return [(a / j, j), (ta, 0.0), (a / j, -j), (0.0, 0.0), (a / j, -j), (td, 0.0),
            (a / jf, jf)]


def _distance(phases: list[tuple[float, float]]) -> float:
    return sample(phases, sum(d for d, _ in phases))[0]


def s_curve(distance: float, v: float, a: float, j: float, final_jerk_distance: float = 0.0
            ) -> list[tuple[float, float]]:
    """Phases (duration, jerk) of a jerk-limited move over `distance` (signed).

    The final jerk (the rounding into the landing) is j, or, with a final_jerk_distance d_f,
    jf = sqrt(a^3 / (6 d_f)): the distance covered while the deceleration ramps to zero.
    Where the distance is too short for the speed, the speed is lowered (bisection).
    """
    d = abs(distance)
    if d <= 0.0:
        return []
    jf = math.sqrt(a ** 3 / (6 * final_jerk_distance)) if final_jerk_distance > 0 else j
    ph = _phases(v, a, j, jf)
    if _distance(ph) > d:
        lo, hi = 0.0, v
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if _distance(_phases(mid, a, j, jf)) <= d else (lo, mid)
        ph = _phases(lo, a, j, jf)
    vmax = sample(ph, sum(t for t, _ in ph[:3]))[1]
    ph[3] = ((d - _distance(ph)) / vmax, 0.0)  # cruise for the rest
    s = 1.0 if distance > 0 else -1.0
    return [(t, s * jk) for t, jk in ph]


def sample(phases: list[tuple[float, float]], t: float) -> tuple[float, float, float]:
    """(displacement, velocity, acceleration) of a profile at time t after its start."""
    x = v = a = 0.0
    for dur, jerk in phases:
        h = min(max(t, 0.0), dur)
        x += v * h + a * h * h / 2 + jerk * h ** 3 / 6
        v += a * h + jerk * h * h / 2
        a += jerk * h
        t -= dur
        if t <= 0:
            break
    return x, v, a


class elevator_controller(CosimSlave):
    description = "Elevator motion controller: S-curve, speed PI with feed-forward, brakes"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        r = self.real
        self.string("landings", "parameter", "0 3 6 9 12 15 18")
        self.integer("start_floor", "parameter", 7)
        self.integer("target_floor", "parameter", 1)
        r("t_call", "parameter", "s", 0.5, "time of the floor request")
        r("speed", "parameter", "m/s", 1.0)
        r("acceleration", "parameter", "m/s2", 0.5)
        r("jerk", "parameter", "m/s3", 0.64)
        r("final_jerk_distance", "parameter", "m", 0.0,
          "distance of the final jerk phase into the landing (0: the nominal jerk)")
        r("sheave_radius", "parameter", "m", 0.17)
        r("roping", "parameter", "1", 2.0)
        r("gravity", "parameter", "m/s2", 9.81)
        # what the controller knows of the installation (for feed-forward)
        r("car_mass", "parameter", "kg", 760.0, "empty car, with sling and pulley beam")
        r("load", "parameter", "kg", 80.0, "in-car load (from the load-weighing device)")
        r("cwt_mass", "parameter", "kg", 970.0)
        r("sheave_inertia", "parameter", "kg.m2", 12.0)
        r("n_ropes", "parameter", "1", 4.0)
        r("rope_density", "parameter", "kg/m", 0.23, "per rope")
        r("sheave_height", "parameter", "m", 21.6)
        r("beam_offset", "parameter", "m", 0.4, "car pulleys below the car floor")
        r("cwt_top_offset", "parameter", "m", 2.5, "counterweight pulley above its bottom")
        r("cwt_position_at_bottom", "parameter", "m", 18.3)
        r("tc_density", "parameter", "kg/m", 0.435)
        r("tc_fix_height", "parameter", "m", 9.0)
        r("tc_length", "parameter", "m", 10.5)
        r("chain_density", "parameter", "kg/m", 0.0)
        r("chain_length", "parameter", "m", 20.0)
        # control
        r("speed_bandwidth", "parameter", "Hz", 3.0)
        r("position_gain", "parameter", "1/s", 2.0)
        r("torque_max", "parameter", "N.m", 900.0)
        r("brake_lift_time", "parameter", "s", 0.6)
        r("brake_drop_time", "parameter", "s", 0.4)
        r("level_tolerance", "parameter", "m", 0.001)
        r("settle_time", "parameter", "s", 0.3)
        r("position", "input", "m", 0.0, "car floor above the lowest landing")
        r("sheave_speed", "input", "rad/s", 0.0)
        r("torque_ref", "output", "N.m", 0.0)
        r("brake_lift", "output", "1", 0.0, "1: lift (open) the brakes, 0: drop them")
        r("x_ref", "output", "m", 0.0)
        r("v_ref", "output", "m/s", 0.0)
        r("a_ref", "output", "m/s2", 0.0)
        r("velocity_measured", "output", "m/s", 0.0)
        r("t_motion_start", "output", "s", -1.0)
        r("profile_time", "output", "s", 0.0, "duration of the planned S-curve")
        self.integer("state", "output", IDLE)

    def exit_initialization_mode(self):
        self._floors = [float(x) for x in self.landings.replace(",", " ").split()]
        for f, name in ((self.start_floor, "start_floor"), (self.target_floor, "target_floor")):
            if not 1 <= f <= len(self._floors):
                raise ValueError(f"{name} = {f}: valid floors are 1..{len(self._floors)}")
        self._G = self.sheave_radius / self.roping
        self._x0 = self._floors[self.start_floor - 1]
        self._x1 = self._floors[self.target_floor - 1]
        self._phases = s_curve(self._x1 - self._x0, self.speed, self.acceleration, self.jerk,
                               self.final_jerk_distance)
        self.profile_time = sum(d for d, _ in self._phases)
        m_lin = self.car_mass + self.load + self.cwt_mass + 2 * self.roping * self.n_ropes \
            * self.rope_density * self.sheave_height
        self._J = self.sheave_inertia + m_lin * self._G ** 2
        wb = 2 * math.pi * self.speed_bandwidth
        self._kp = wb * self._J / self._G
        self._ki = self._kp * wb / 4
        # the static torque is linear in the car's position: two numbers, once
        self._ts0 = self.static_torque(0.0)
        self._ts1 = self.static_torque(1.0) - self._ts0
        self._integral = 0.0
        self._t_state = 0.0
        self._settled = 0.0
        self._hold = 0.0
        self.x_ref = self._x0

    def static_torque(self, x: float) -> float:
        """Expected rope-side load torque at car position x (positive: car side heavier)."""
        g, n, rho = self.gravity, self.n_ropes, self.rope_density
        y_w = self.cwt_position_at_bottom - x
        l_c = self.sheave_height - (x - self.beam_offset)
        l_w = self.sheave_height - (y_w + self.cwt_top_offset)
        w_tc = self.tc_density * g * (x - self.tc_fix_height + self.tc_length) / 2
        lb = (x + y_w - self.chain_length) / 2
        w_chc, w_chw = self.chain_density * g * (x - lb), self.chain_density * g * (y_w - lb)
        t_c = ((self.car_mass + self.load) * g + w_tc + w_chc) / self.roping
        t_w = (self.cwt_mass * g + w_chw) / self.roping
        return self.sheave_radius * (t_c - t_w + n * rho * g * (l_c - l_w))

    def do_step(self, t, dt):
        t1 = t + dt
        v = self.sheave_speed * self._G
        self.velocity_measured = v
        x = self.position
        st = self.state
        if st == IDLE and t1 >= self.t_call:
            st, self._t_state = (LIFT, t1) if self._phases else (DONE, t1)
        elif st == LIFT and t1 - self._t_state >= self.brake_lift_time:
            st, self._t_state = MOVE, t1
            self.t_motion_start = t1
        elif st == MOVE and t1 - self._t_state >= self.profile_time:
            st, self._t_state = LEVEL, t1
        elif st == LEVEL:
            ok = abs(x - self._x1) < self.level_tolerance and abs(v) < 0.005
            self._settled = self._settled + dt if ok else 0.0
            if self._settled >= self.settle_time or t1 - self._t_state > 3.0:
                st, self._t_state = DROP, t1
        elif st == DROP and t1 - self._t_state >= self.brake_drop_time:
            st, self._t_state = DONE, t1
            self._hold = self.torque_ref  # released linearly over 0.2 s once the brakes hold
        self.state = st
        if st == MOVE:
            dx, self.v_ref, self.a_ref = sample(self._phases, t1 - self._t_state)
            self.x_ref = self._x0 + dx
        elif st in (LEVEL, DROP):
            self.x_ref, self.v_ref, self.a_ref = self._x1, 0.0, 0.0
        self.brake_lift = 1.0 if st in (LIFT, MOVE, LEVEL) else 0.0
        if st in (LIFT, MOVE, LEVEL, DROP):
            e = self.v_ref + self.position_gain * (self.x_ref - x) - v
            self._integral += e * dt
            torque = (self._ts0 + self._ts1 * x + self._J * self.a_ref / self._G
                      + self._kp * e + self._ki * self._integral)
        elif st == DONE:
            torque = self._hold * max(0.0, 1.0 - (t1 - self._t_state) / 0.2)
        else:
            torque = 0.0
        self.torque_ref = min(max(torque, -self.torque_max), self.torque_max)
        return True

"""Load schedule: the in-car load changed at standstill, as the thesis' sag-and-bounce load
case (3.3) does it.

Loading from t_load: m(mu) = m_c (3 mu - mu^3) / 2 with mu = (t - t_load) / t_sat up to 1,
m_c after (eq. 12: zero slope at full load). Unloading from t_unload over t_unload_duration
by the Hermite blend of eqs. (13)-(15): m = m_c H1(xi), H1 = (2 - 3 xi + xi^3) / 4, with xi
running from -1 to 1 (H2 = 1 - H1 is the share already out). The thesis prints H1 twice
and gives neither xi's range nor the unloading time; the range [-1, 1] is the one on which
H1 falls from 1 to 0 with zero slope at both ends, and the duration defaults to t_sat.
"""

from __future__ import annotations

from elevator_fmu_kit import CosimSlave


def load_curve(t: float, m_c: float, t_load: float, t_sat: float, t_unload: float,
               t_out: float) -> float:
    """In-car load added at time t (kg)."""
    if t <= t_load:
        return 0.0
    if t < t_unload:
        mu = min((t - t_load) / t_sat, 1.0)
        return m_c * (3.0 * mu - mu ** 3) / 2.0
    xi = min(-1.0 + 2.0 * (t - t_unload) / t_out, 1.0)
    return m_c * (2.0 - 3.0 * xi + xi ** 3) / 4.0


class elevator_load(CosimSlave):
    description = "In-car load schedule: loading by eq. (12), unloading by a Hermite blend"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        r = self.real
        r("mass", "parameter", "kg", 89.0, "load added (m_c)")
        r("t_load", "parameter", "s", 5.0, "loading starts")
        r("t_sat", "parameter", "s", 0.2, "saturation time of the loading")
        r("t_unload", "parameter", "s", 15.0, "unloading starts (after loading has ended)")
        r("t_unload_duration", "parameter", "s", 0.2, "the Hermite blend's duration")
        r("load_change", "output", "kg", 0.0, "load added to the car since the start")

    def exit_initialization_mode(self):
        if self.t_sat <= 0 or self.t_unload_duration <= 0:
            raise ValueError(f"t_sat = {self.t_sat} s, t_unload_duration = "
                             f"{self.t_unload_duration} s: both must be > 0")
        if self.t_unload < self.t_load + self.t_sat:
            raise ValueError(f"t_unload = {self.t_unload} s: must be at or after the end of "
                             f"loading, t_load + t_sat = {self.t_load + self.t_sat} s")

    def do_step(self, t, dt):
        self.load_change = load_curve(t + dt, self.mass, self.t_load, self.t_sat,
                                      self.t_unload, self.t_unload_duration)
        return True

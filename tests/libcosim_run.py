"""Run an extracted SSP in libcosim (libcosimpy) for N base steps, saving the car's position
and acc_z after each step: python libcosim_run.py SSP_DIR N OUT.npy (run in a subprocess:
libcosim steps the FMUs from worker threads, and a deadlock must fail, not hang)."""

import sys

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

log_output_level(CosimLogLevel.ERROR)
ex = CosimExecution.from_ssp_file(ssp_path=sys.argv[1])
obs = CosimObserver.create_last_value()
ex.add_observer(observer=obs)
car = ex.slave_index_from_instance_name("car")
vr = {v.name.decode(): v.reference for v in ex.slave_variables(slave_index=car)}
refs = [vr["position"], vr["acc_z"]]
rows = []
for _ in range(int(sys.argv[2])):
    ex.step()
    rows.append(obs.last_real_values(slave_index=car, variable_references=refs))
np.save(sys.argv[3], np.array(rows))

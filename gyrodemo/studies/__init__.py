"""Studies of many runs: the thesis's results reproduced, gain sweeps, maps and metrics.

- :mod:`.reproduce`, :mod:`.figures` and :mod:`.report`: every result of the thesis run
  again, its figures and the generated report (``gyrodemo reproduce``);
- :mod:`.sweeps`, :mod:`.sweep_report`: gain sweeps, in-process or on Dask (``gd.sweep``);
- :mod:`.workspace_map`: where in its workspace an arm reaches and follows a path;
- :mod:`.metrics`, :mod:`.waypoint_metrics`: what a run is measured by (deviation,
  orientation error, settling, waypoints passed).
"""

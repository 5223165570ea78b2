"""gyrodemo: gyroscopic path steering of robot arms, simulated with Pinocchio.

The public API::

    import gyrodemo as gd
    robot = gd.load_robot("wam7")
    sc = gd.scenario("wam7-gyro-full")
    res = gd.simulate(sc)
    tau, terms = gd.Controller(robot, sc).torque(q, v)
"""

__version__ = "0.1.0"

from gyrodemo.errors import GyrodemoError, InvalidScenario, SimulationDiverged
from gyrodemo.law.control import LAW_ONLY_SETTINGS, TERM_NAMES, Controller, ControlStep
from gyrodemo.orientations import orientation_kinds, orientation_mode
from gyrodemo.paths import path_kinds, path_type
from gyrodemo.replay import replay
from gyrodemo.robots import Robot, load_robot, robot_names
from gyrodemo.scenario import load_scenario_file, scenario, scenario_names, validate, with_changes
from gyrodemo.scenario_fields import Scenario
from gyrodemo.settings_tables import PARAM_RANGES, SLIDERS
from gyrodemo.simulation import Result, simulate
from gyrodemo.simulator import Simulator
from gyrodemo.studies.sweeps import sweep
from gyrodemo.tape import Tape

__all__ = [
    "__version__",
    "LAW_ONLY_SETTINGS",
    "PARAM_RANGES",
    "SLIDERS",
    "TERM_NAMES",
    "ControlStep",
    "Controller",
    "GyrodemoError",
    "InvalidScenario",
    "Result",
    "Robot",
    "Scenario",
    "SimulationDiverged",
    "Simulator",
    "Tape",
    "load_robot",
    "load_scenario_file",
    "orientation_kinds",
    "orientation_mode",
    "path_kinds",
    "path_type",
    "replay",
    "robot_names",
    "scenario",
    "scenario_names",
    "simulate",
    "sweep",
    "validate",
    "with_changes",
]

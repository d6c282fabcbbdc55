"""Named experiments shipped as YAML files: :mod:`.spec` reads them, :mod:`.runner` runs them.

:mod:`.spec` is pure; :mod:`.runner` starts the rig's node processes (it imports rclpy
only inside :func:`~seesaw_ros.experiments.runner.run_experiment`).
"""

from seesaw_ros.experiments.spec import (
    EXPERIMENTS_DIR, ExperimentSpec, experiment_path, list_experiments, load_experiment,
)

__all__ = [
    "EXPERIMENTS_DIR",
    "ExperimentSpec",
    "experiment_path",
    "list_experiments",
    "load_experiment",
]

"""feedfreq from Python: the reaching tasks of Harnack et al. (2022) with their mistake-correcting
teacher as Gymnasium environments, the paper's greedy test protocol, and the study's statistics.

Everything is computed by the Rust crates of feedfreq (``feedfreq._core``), so a Python agent
faces bit for bit the task, teacher and evaluation a Rust CACLA agent faces::

    import gymnasium as gym, feedfreq
    env = gym.make("feedfreq/Reaching-kuka2-v0", ask_likelihood=0.5)
    obs, info = env.reset(seed=1)
    envs = gym.make_vec("feedfreq/Reaching-kuka2-v0", num_envs=16)   # 16 copies, stepped in Rust
    feedfreq.Study("experiments/table3.toml", scale="quick").run()     # the CLI's study

Importing the package registers the environments (see ``feedfreq.envs``).
"""

from . import _core, stats
from ._core import NUMERICS_VERSION, ActorPolicy
from .envs import CONDITIONS, ReachingEnv, ReachingVectorEnv, ResetNeeded, Schedule, register_environments, register_robots
from .evaluation import Evaluation, evaluate
from .runs import load_runs
from .study import Agent, Learner, Study, Task, learner, train_run

#: The package's version: the extension crate's (crates/py/Cargo.toml), which pyproject.toml's
#: equals (a test holds them together).
__version__: str = _core.__version__

__all__ = [
    "ActorPolicy",
    "Agent",
    "Learner",
    "Study",
    "Task",
    "learner",
    "train_run",
    "CONDITIONS",
    "Evaluation",
    "NUMERICS_VERSION",
    "ReachingEnv",
    "ReachingVectorEnv",
    "ResetNeeded",
    "Schedule",
    "evaluate",
    "load_runs",
    "register_environments",
    "register_robots",
    "stats",
    "__version__",
]

register_environments()

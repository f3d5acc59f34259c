"""Train PPO on RotorGroundEffect-v1: `agents.train` with its default --algo ppo.

    python -m agents.train_ppo --seed 0 --out runs/ppo_seed0

Kept so that the commands recorded in the shipped results' run.json files run as they were
written; `python -m agents.train --help` lists the options.
"""

from __future__ import annotations

import sys

from agents.train import main, parse_args, train  # noqa: F401 (this module's interface)

if __name__ == "__main__":
    sys.exit(main())

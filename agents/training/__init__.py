"""Training SB3 agents in the UAV envs: the run's config (``config``), what it is built from (``build``: envs, scenario
pool, model), the run loop with checkpoints and exact resume (``run``, ``run_state``), validation and callbacks
(``validation``), what a run writes and its export as a shipped agent (``outputs``), runs over seeds (``seeds``),
``uav-train`` (``cli``); the scenario pool (``pool``) and SB3 over the native vector env (``sb3_vec``, and
``mixed_vec``: the shield on in part of the envs, with ``anchor`` keeping the shielded actions near the start
policy's and ``shield_penalty`` costing the plain legs the shield's test flags); demonstrations, behaviour cloning
and DAgger (``demos``, ``bc``, and the exact experts ``ctg_expert`` and ``ctg_expert_continuous``), or fine-tuning
from a model (``init_from``); the shaping study (``study``) and training throughput (``throughput``). Kept light:
import the modules you need."""

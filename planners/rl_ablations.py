"""The rl study's single-setting ablations (studies/study_rl.md), each a registered variant.

Each switches one setting of a headline configuration (MODE, QSMODE-literal, QSMODE,
DQSMODE-literal, DQSMODE): a learning setting on in the literal QSMODE, off in the learning one, or
one setting of the learning DQSMODE's network back to its first learning configuration. They take
part in the rl study only (``studies = ("rl-ablation",)``), where each runs as the planner it varies
with its one setting changed, on the study's common seeds, so its records name that planner and
carry the ablation's name as their variant. Each also runs by name:
``python -m rp2b run QSMODE-cells M22``.

The names are those of the study's tables.
"""
from __future__ import annotations

from rp2b.registry import REGISTRY, register_variant

from .qsmode import DQSMODE, QSMODE

_LITERAL = REGISTRY["QSMODE-literal"]
_ABLATION = ("rl-ablation",)

# one learning setting switched on in the literal QSMODE
register_variant("literal+cells", _LITERAL, studies=_ABLATION, mode2_transitions="cells")
register_variant("literal+pessimistic", _LITERAL, studies=_ABLATION, q_init="pessimistic")
register_variant("literal+backward", _LITERAL, studies=_ABLATION, update_order="backward")
register_variant("literal+no_revisit", _LITERAL, studies=_ABLATION, rollout_rule="no_revisit")
register_variant("literal+reward_table", _LITERAL, studies=_ABLATION, reward_table=True)
# one learning setting switched off in the learning QSMODE
register_variant("QSMODE-cells", QSMODE, studies=_ABLATION, mode2_transitions="waypoints")
register_variant("QSMODE-pessimistic", QSMODE, studies=_ABLATION, q_init="zero")
register_variant("QSMODE-backward", QSMODE, studies=_ABLATION, update_order="forward")
register_variant("QSMODE-no_revisit", QSMODE, studies=_ABLATION, rollout_rule="stay")
register_variant("QSMODE-reward_table", QSMODE, studies=_ABLATION, reward_table=False)
register_variant("QSMODE+prefix_chains", QSMODE, studies=_ABLATION, chain_paths="all")
# one setting of the learning DQSMODE's network switched back to the first learning configuration
register_variant("DQSMODE-replay_known", DQSMODE, studies=_ABLATION, dqn_known="experienced")
register_variant("DQSMODE-held_chains", DQSMODE, studies=_ABLATION, dqn_chain_store="once")
register_variant("DQSMODE-paper_memory", DQSMODE, studies=_ABLATION, replay_memory=20000, batch_size=128)

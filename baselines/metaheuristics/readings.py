"""The fidelity readings of docs/fidelity.md, each a registered variant: one algorithm with the
setting that tests one likely cause of its rank difference from the paper's Table 2.

They take part in the fidelity study (``studies`` holds ``"fidelity"``), where each runs as the
planner it varies with its settings changed, on that planner's seeds and the main study's maps, and
is put in its planner's place to see how the ranking moves. The four marked ``"paper-like"`` are
the settings that, together, bring the ranking closest to the paper's (docs/fidelity.md, "the
paper-like combination"); each also answers to ``<planner>-paper-like``. Every reading runs by name:
``python -m rp2b run CMAES-paper-like M1``.
"""
from __future__ import annotations

from rp2b.registry import register_variant

from .cmaes import CMAES
from .fa import FA
from .hho import HHO
from .mfo import MFO
from .sa import SA

_READING = ("fidelity",)
_PAPER_LIKE = ("fidelity", "paper-like")

# CMAES: Friedman rank 4 here, 18 in the paper
register_variant("CMAES-no-restart", CMAES, studies=_READING, restart=False)
register_variant("CMAES-rates-in-waypoints", CMAES, studies=_READING, rate_dimension="waypoints")
register_variant("CMAES-popsize-30", CMAES, studies=_READING, popsize=30)
register_variant("CMAES-yarpiz-popsize", CMAES, studies=_READING, popsize_factor=10)
register_variant("CMAES-yarpiz", CMAES, studies=_READING, popsize_factor=10, restart=False)
register_variant("CMAES-table1-no-restart", CMAES, studies=_READING, rate_dimension="waypoints", popsize=30,
                 restart=False)
register_variant("CMAES-small-step-no-restart", CMAES, studies=_READING, sigma0=0.05, restart=False)
register_variant("CMAES-step-0.3m-no-restart", CMAES, studies=_PAPER_LIKE, aliases=("CMAES-paper-like",),
                 sigma0=0.015, restart=False)
# FA: 10 here, 7 in the paper
register_variant("FA-raw-distance", FA, studies=_READING, distance="raw")
# HHO: 11 here, 15 in the paper
register_variant("HHO-iteration-schedule", HHO, studies=_READING, schedule="iterations")
register_variant("HHO-no-decay", HHO, studies=_READING, energy_decay=False)
register_variant("HHO-reference-accounting", HHO, studies=_READING, accounting="reference")
register_variant("HHO-reference-accounting-unclipped", HHO, studies=_READING, accounting="reference",
                 clip_dives=False)
register_variant("HHO-reference-accounting-iteration-schedule", HHO, studies=_PAPER_LIKE,
                 aliases=("HHO-paper-like",), accounting="reference", schedule="iterations")
register_variant("HHO-reference-accounting-iteration-schedule-unclipped", HHO, studies=_READING,
                 accounting="reference", schedule="iterations", clip_dives=False)
register_variant("HHO-reference-accounting-no-decay", HHO, studies=_READING, accounting="reference",
                 energy_decay=False)
register_variant("HHO-sequential", HHO, studies=_READING, moves="sequential")
register_variant("HHO-sequential-reference-accounting-iteration-schedule", HHO, studies=_READING,
                 moves="sequential", accounting="reference", schedule="iterations")
register_variant("HHO-sequential-reference-accounting-iteration-schedule-unclipped", HHO, studies=_READING,
                 moves="sequential", accounting="reference", schedule="iterations", clip_dives=False)
# MFO: 16 here, 12 in the paper
register_variant("MFO-a-from-minus2-to-minus1", MFO, studies=_PAPER_LIKE, aliases=("MFO-paper-like",),
                 a_start=-2, a_end=-1)
# SA: 12 here, 8 in the paper
register_variant("SA-absolute-delta", SA, studies=_PAPER_LIKE, aliases=("SA-paper-like",), delta="absolute")
register_variant("SA-constant-sigma", SA, studies=_READING, sigma_damp=1.0)
register_variant("SA-heris-population", SA, studies=_READING, pop_size=10)
register_variant("SA-heris-population-absolute-delta", SA, studies=_READING, pop_size=10, delta="absolute")

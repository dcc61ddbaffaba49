"""`bodiffusion evaluate --proportions`: the same evaluation on bodies of other proportions.

Each variant poses every clip on our skeleton with some parts longer or shorter, takes that body's
three points, calibrates them by head height as the page does, and compares the result with the
same motion on our skeleton walking the calibrated path (data/proportions.py). A model that has
learnt people rather than one skeleton stays near its own row in every variant. Where legs or torso
differ, that comparison has a floor no model can go under (the true motion hung under the calibrated
head, as every prediction is, is off it); so each variant is also scored against that hung truth —
the pose alone, what a model can change.
"""
from __future__ import annotations

from typing import Callable

from ..core.skeleton import Skeleton
from ..data.proportions import proportioned

# Single parts at the edges of adult variation against a body of the same height, and two whole
# bodies mixing them.
VARIANTS = {
    "ours": {},
    "arms +8 %": {"arms": 1.08}, "arms −8 %": {"arms": 0.92},
    "legs +7 %": {"legs": 1.07}, "legs −7 %": {"legs": 0.93},
    "shoulders +15 %": {"shoulders": 1.15}, "torso +8 %": {"torso": 1.08},
    "long limbs, short torso": {"arms": 1.06, "legs": 1.05, "torso": 0.94},
    "short legs, long torso, broad": {"legs": 0.94, "torso": 1.06, "shoulders": 1.1, "arms": 0.96},
}


def proportions_report(evaluate_on: Callable[[Skeleton], dict], skeleton: Skeleton) -> dict:
    """`evaluate_on(body)` → an evaluation report, for each variant's body; their rows side by side."""
    rows = {}
    for name, scales in VARIANTS.items():
        report = evaluate_on(proportioned(skeleton, scales))
        rows[name] = {"scales": scales, "overall": report["overall"], "per_source": report["per_source"],
                      "floor_mpjpe_cm": report["floor_mpjpe_cm"], "hung_mpjpe_cm": report["hung_mpjpe_cm"]}
    own, own_hung = rows["ours"]["overall"]["mpjpe_cm"], rows["ours"]["hung_mpjpe_cm"]
    for row in rows.values():
        row["mpjpe_vs_ours"] = row["overall"]["mpjpe_cm"] / own
        row["hung_vs_ours"] = row["hung_mpjpe_cm"] / own_hung
    return {"variants": rows, **{k: v for k, v in report.items() if k not in ("overall", "per_source", "per_subject",
                                                                           "floor_mpjpe_cm", "hung_mpjpe_cm")}}


def print_proportions(report: dict) -> None:
    print(f"{'body':32s}{'MPJPE':>9s}{'Lower PE':>10s}{'Hand PE':>9s}{'vs ours':>9s}{'floor':>9s}{'hung':>9s}{'vs ours':>9s}")
    for name, row in report["variants"].items():
        o = row["overall"]
        print(f"{name:32s}{o['mpjpe_cm']:9.3f}{o['lower_pe_cm']:10.3f}{o['hand_pe_cm']:9.3f}{row['mpjpe_vs_ours']:9.3f}"
              f"{row['floor_mpjpe_cm']:9.3f}{row['hung_mpjpe_cm']:9.3f}{row['hung_vs_ours']:9.3f}")

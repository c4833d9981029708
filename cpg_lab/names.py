"""How a reader is shown the hands, the CPGs and the fingers: written once for the analysis's tables and
figures and the replay's animation, so that both name and colour them alike."""
from __future__ import annotations

CPG_ORDER = ("S", "M", "C", "H")   # the paper's four CPGs (Sect. 2.3), in its order
HAND_LABELS = {"icub": "iCub", "dlr": "DLR/HIT II"}
FINGER_COLOURS = {"index": "tab:blue", "thumb": "tab:red"}   # matplotlib's names


def cpg_key(name) -> str:
    """A CPG's name as conf/cpg names it ('H', also 'CPG-H', 'cpg_h') as S/M/C/H where it is one."""
    s = str(name).strip()
    u = s.upper().removeprefix("CPG").lstrip("-_ ")
    return u if u in CPG_ORDER else s


def cpg_label(name) -> str:
    k = cpg_key(name)
    return f"CPG-{k}" if k in CPG_ORDER else str(name)


def hand_label(name) -> str:
    n = str(name).lower()
    for k, v in HAND_LABELS.items():
        if k in n:
            return v
    return str(name)

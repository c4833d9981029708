"""Writes urdf/icub_hand.urdf and urdf/dlr_hit_hand2.urdf from the published numbers (docs/physics.md).

Run `python urdf/generate.py` after changing a number here; the URDFs are committed so that the
project loads them as plain files. Our own frames (not the robots'): hand frame at the palm centre,
x across the palm (thumb side negative), y along the fingers, z the palm normal (the side the fingers
flex towards). Every finger link's frame sits at its proximal joint with the link along +y.
Self-collision is off in the simulation, so only the object touches the hand.
"""
from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent

# Appendix 7.1: (mass kg, inertia about the link's axis, inertia across it) for proximal, medial, distal.
ICUB_LINKS = [(0.012, 0.96e-7, 4.68e-7), (0.011, 0.88e-7, 3.09e-7), (0.011, 0.88e-7, 2.24e-7)]
DLR_LINKS = [(0.0694, 3.0176e-6, 1.6723e-5), (0.0274, 1.3716e-6, 2.1146e-6), (0.0253, 1.1650e-6, 1.8993e-6)]
# Zero-length links between two joints at the same place (abduction → flexion, opposition → abduction).
KNUCKLE = (1e-4, 1e-9, 1e-9)

HANDS = {
    "icub_hand": dict(
        palm=(0.047, 0.050, 0.025),  # width (x), length (y), thickness (z): 34–60 mm wide → 47
        radius=0.006,  # fingers ⌀ 12 mm
        index=dict(base=(-0.008, 0.025, 0.0), phalanges=(0.0259, 0.0220, 0.0168)),
        middle=dict(base=(0.006, 0.025, 0.0), phalanges=(0.0259, 0.0220, 0.0168)),
        thumb=dict(base=(-0.0235, -0.005, 0.0), yaw_deg=0.0, metacarpal=0.0211,
                   phalanges=(0.0260, 0.0220, 0.0168)),
        links=ICUB_LINKS,
        opposition_limit_deg=130.0,
    ),
    "dlr_hit_hand2": dict(
        palm=(0.090, 0.108, 0.030),
        radius=0.010,  # fingers ⌀ 20 mm
        # From the flange (x lateral, z along the hand): index (-0.0025, 0.0368, 0.1078),
        # thumb (0.0622, 0.0444, 0.0787); here relative to the palm centre 0.054 up the hand.
        index=dict(base=(0.0025, 0.054, 0.0), phalanges=(0.055, 0.025, 0.025)),
        middle=dict(base=(0.0405, 0.054, 0.0), phalanges=(0.055, 0.025, 0.025)),
        thumb=dict(base=(-0.0622, 0.0247, 0.0076), yaw_deg=-35.0, metacarpal=0.0,
                   phalanges=(0.055, 0.025, 0.025)),
        links=DLR_LINKS,
        opposition_limit_deg=130.0,
    ),
}


def _f(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _inertial(mass: float, i_axis: float, i_across: float, length: float) -> str:
    return (f'    <inertial><origin xyz="{_f(0, length / 2, 0)}"/><mass value="{mass:.6g}"/>'
            f'<inertia ixx="{i_across:.6g}" ixy="0" ixz="0" iyy="{i_axis:.6g}" iyz="0" izz="{i_across:.6g}"/>'
            '</inertial>\n')


def _segment_shapes(length: float, radius: float, tip_sphere: bool) -> str:
    """A cylinder along +y plus a sphere at its far end: a capsule chain check_urdf accepts."""
    out = ""
    for tag in ("visual", "collision"):
        if length > 0:
            out += (f'    <{tag}><origin xyz="{_f(0, length / 2, 0)}" rpy="{_f(math.pi / 2, 0, 0)}"/>'
                    f'<geometry><cylinder radius="{radius:.6g}" length="{length:.6g}"/></geometry></{tag}>\n')
        if tip_sphere:
            out += (f'    <{tag}><origin xyz="{_f(0, length, 0)}"/>'
                    f'<geometry><sphere radius="{radius:.6g}"/></geometry></{tag}>\n')
    return out


def _link(name: str, length: float, radius: float, dyn: tuple[float, float, float], shapes: bool = True) -> str:
    body = _inertial(*dyn, length) + (_segment_shapes(length, radius, True) if shapes else "")
    return f'  <link name="{name}">\n{body}  </link>\n'


def _joint(name: str, kind: str, parent: str, child: str, xyz, rpy=(0, 0, 0), axis=(1, 0, 0),
           limit_deg: tuple[float, float] | None = None, effort: float = 10.0) -> str:
    s = (f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
         f'<origin xyz="{_f(*xyz)}" rpy="{_f(*rpy)}"/>')
    if kind != "fixed":
        lo, hi = (math.radians(v) for v in limit_deg)
        s += f'<axis xyz="{_f(*axis)}"/><limit lower="{lo:.6g}" upper="{hi:.6g}" effort="{effort}" velocity="100"/>'
    return s + "</joint>\n"


def _flexing_chain(prefix: str, parent: str, origin, phalanges, radius, links, joint_names, kind="revolute") -> str:
    """Proximal, medial, distal phalanx, each behind a flexion joint about +x (tip towards +z), and a
    massless-in-effect `<prefix>_tip` frame at the fingertip for sensing."""
    out, prev, xyz = "", parent, origin
    for (jname, length, dyn, seg) in zip(joint_names, phalanges, links, ("proximal", "medial", "distal")):
        child = f"{prefix}_{seg}"
        out += _joint(jname, kind, prev, child, xyz, limit_deg=(0.0, 90.0))
        out += _link(child, length, radius, dyn)
        prev, xyz = child, (0.0, length, 0.0)
    out += _joint(f"{prefix}_tip", "fixed", prev, f"{prefix}_tip", xyz)
    out += _link(f"{prefix}_tip", 0.0, radius, KNUCKLE, shapes=False)
    return out


def hand_urdf(name: str, h: dict) -> str:
    w, l, t = h["palm"]
    r = h["radius"]
    out = f'<?xml version="1.0"?>\n<!-- Written by urdf/generate.py: edit the numbers there. -->\n<robot name="{name}">\n'
    out += ('  <link name="palm">\n    <inertial><mass value="0.1"/>'
            '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>\n')
    for tag in ("visual", "collision"):
        out += f'    <{tag}><geometry><box size="{_f(w, l, t)}"/></geometry></{tag}>\n'
    out += "  </link>\n"
    # Index: abduction about the palm normal, then MCP (held straight), PIP, DIP.
    out += _joint("index_aa", "revolute", "palm", "index_knuckle", h["index"]["base"], axis=(0, 0, 1),
                  limit_deg=(-15.0, 15.0))
    out += _link("index_knuckle", 0.0, r, KNUCKLE, shapes=False)
    out += _flexing_chain("index", "index_knuckle", (0, 0, 0), h["index"]["phalanges"], r, h["links"],
                          ("index_mcp", "index_pip", "index_dip"))
    # Middle: present for contact, rigid.
    out += _flexing_chain("middle", "palm", h["middle"]["base"], h["middle"]["phalanges"], r, h["links"],
                          ("middle_mcp", "middle_pip", "middle_dip"), kind="fixed")
    # Thumb: base (fixed yaw in the palm plane, negative towards the index), opposition about -y (turns the flexion plane from the
    # palm's plane, at 0, to the palm's normal, at 90°), abduction, metacarpal, MCP, PIP/IP, DIP.
    th = h["thumb"]
    out += _joint("thumb_base", "fixed", "palm", "thumb_base", th["base"], rpy=(0, 0, math.radians(th["yaw_deg"])))
    out += _link("thumb_base", 0.0, r, KNUCKLE, shapes=False)
    out += _joint("thumb_opposition", "revolute", "thumb_base", "thumb_rotator", (0, 0, 0), axis=(0, -1, 0),
                  limit_deg=(0.0, h["opposition_limit_deg"]))
    # After the rotator a fixed quarter turn about y maps the flexion axis +x onto the palm's normal at
    # zero opposition, so that flexing the thumb at 0° moves its tip towards the index in the palm plane.
    out += _link("thumb_rotator", 0.0, r, KNUCKLE, shapes=False)
    out += _joint("thumb_aa", "revolute", "thumb_rotator", "thumb_metacarpal", (0, 0, 0),
                  rpy=(0, math.pi / 2, 0), axis=(0, 0, 1), limit_deg=(-15.0, 15.0))
    m = th["metacarpal"]
    out += _link("thumb_metacarpal", m, r, (0.004, 1e-8, 1e-7) if m > 0 else KNUCKLE, shapes=m > 0)
    out += _flexing_chain("thumb", "thumb_metacarpal", (0, m, 0), th["phalanges"], r, h["links"],
                          ("thumb_mcp", "thumb_pip", "thumb_dip"))
    return out + "</robot>\n"


if __name__ == "__main__":
    for name, spec in HANDS.items():
        (HERE / f"{name}.urdf").write_text(hand_urdf(name, spec))
        print("wrote", HERE / f"{name}.urdf")

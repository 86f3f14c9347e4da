"""Atlas's joint groups, by joint name (free of Drake)."""

#: Joint groups by name pattern: group -> predicate on the joint name.
JOINT_GROUPS = {
    "left_leg": lambda n: n.startswith("l_leg_"),
    "right_leg": lambda n: n.startswith("r_leg_"),
    "back": lambda n: n.startswith("back_"),
    "left_arm": lambda n: n.startswith("l_arm_"),
    "right_arm": lambda n: n.startswith("r_arm_"),
    "neck": lambda n: n.startswith("neck_"),
}
#: The gain groups of ``ControllerConfig.gains`` in terms of JOINT_GROUPS.
GAIN_GROUP_MEMBERS = {
    "legs": ("left_leg", "right_leg"),
    "back": ("back",),
    "arms": ("left_arm", "right_arm"),
    "neck": ("neck",),
}


def gain_group_indices(names) -> dict[str, list[int]]:
    """Gain group (legs, back, arms, neck) -> indices of its joints in ``names`` (groups
    with no joint there left out)."""
    out = {}
    for group, members in GAIN_GROUP_MEMBERS.items():
        idx = [i for i, n in enumerate(names) if any(JOINT_GROUPS[m](n) for m in members)]
        if idx:
            out[group] = idx
    return out


#: The six joints of each leg, hip to ankle.
LEG_JOINT_SUFFIXES = ("hpz", "hpx", "hpy", "kny", "aky", "akx")

#: Link groups of ``model_error.mass_scale``, by link name.
LINK_GROUPS = {
    "torso": ("pelvis", "ltorso", "mtorso", "utorso"),
    "head": ("head",),
    "arms": tuple(
        f"{p}_{n}" for p in "lr" for n in ("clav", "scap", "uarm", "larm", "ufarm", "lfarm", "hand")
    ),
    "legs": tuple(
        f"{p}_{n}" for p in "lr" for n in ("uglut", "lglut", "uleg", "lleg", "talus", "foot")
    ),
}

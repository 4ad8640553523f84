"""The unit-suffix rule: a name ending in one of ``SUFFIXES`` is in that unit, SI, spelled
in lower case after the quantity (``v_max_m_s``, ``p_m_s``, ``u_v``). One table for message
fields, config keys and the units a ConfigReply names. Units are printable ASCII, as the wire
carries them.

``LEGACY`` lists the spellings config keys had before the rule, with what it spells instead;
``respelled`` gives a legacy key's new name, for a refusal that names it.
"""
SUFFIXES: dict[str, str] = {
    "_v_per_m_per_s": "V/(m*s)",  # an integral gain (K_i)
    "_v_per_m_s2": "V*s^2/m",  # a mass with the input in volts (θ_M)
    "_v_per_m_s": "V*s/m",     # a viscous coefficient (θ_B)
    "_v_per_m2": "V/m^2",
    "_v_per_m": "V/m",         # a stiffness
    "_s_per_m": "s/m",        # a slope over velocity
    "_m_s2": "m/s^2",
    "_m_s": "m/s",
    "_rad_s": "rad/s",
    "_per_s": "1/s",           # a rate or a bandwidth (k1)
    "_hz": "Hz",
    "_m": "m",
    "_s": "s",
    "_us": "us",
    "_v": "V",
}
LEGACY: dict[str, str] = {"_V_per_m_s": "_v_per_m_per_s", "_V_per_mps2": "_v_per_m_s2",
                          "_V_per_mps": "_v_per_m_s",
                          "_V_per_m": "_v_per_m", "_mps2": "_m_s2", "_mps": "_m_s", "_V": "_v"}


def suffix_of(name: str) -> str:
    """The longest suffix of the rule (or of ``LEGACY``) that ``name`` ends in, else ""."""
    return max((s for s in (*SUFFIXES, *LEGACY) if name.endswith(s)), key=len, default="")


def unit_of(name: str) -> str:
    """The unit a name's suffix states ("" when it states none)."""
    s = suffix_of(name)
    return SUFFIXES.get(LEGACY.get(s, s), "")


def respelled(name: str) -> str | None:
    """The rule's spelling of ``name`` when it ends in a legacy suffix, else None."""
    s = suffix_of(name)
    return name[:-len(s)] + LEGACY[s] if s in LEGACY else None

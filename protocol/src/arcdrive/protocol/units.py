"""The unit-suffix rule: a name ending in one of ``SUFFIXES`` is in that unit, SI, spelled
in lower case after the quantity (``v_max_m_s``, ``p_m_s``, ``u_v``). One table for message
fields, config keys and the units a ConfigReply names. Units are printable ASCII, as the wire
carries them.

``LEGACY`` lists spellings still found in config keys, with what the rule spells instead.
"""
SUFFIXES: dict[str, str] = {
    "_m_s2": "m/s^2",
    "_m_s": "m/s",
    "_rad_s": "rad/s",
    "_hz": "Hz",
    "_m": "m",
    "_s": "s",
    "_us": "us",
    "_v": "V",
}
LEGACY: dict[str, str] = {"_mps2": "_m_s2", "_mps": "_m_s", "_V": "_v"}


def suffix_of(name: str) -> str:
    """The longest suffix of the rule (or of ``LEGACY``) that ``name`` ends in, else ""."""
    return max((s for s in (*SUFFIXES, *LEGACY) if name.endswith(s)), key=len, default="")


def unit_of(name: str) -> str:
    """The unit a name's suffix states ("" when it states none)."""
    s = suffix_of(name)
    return SUFFIXES.get(LEGACY.get(s, s), "")

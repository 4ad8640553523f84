"""The EMPS files and column maps the replay tests share (a conftest is not importable by name)."""
from pathlib import Path

EMPS = Path(__file__).resolve().parents[1] / "data" / "emps"
G_TAU = 35.15065188   # N/V, the rig's motor gain (README of the data)
FIT_COLUMNS = "time=time_s,position=position_m,input=control_V*35.15065188,reference=position_ref_m"
REPLAY_COLUMNS = "time=time_s,position=position_m,input=control_V,reference=position_ref_m"
PULSES = ",added_input=pulse_N"   # the pulses add to control_V (5 V, whatever the column's name says)

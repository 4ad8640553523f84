"""The DBC (cantools) and the EDS (canopen) agree bit for bit with the Python layouts."""
import struct

import cantools  # installed by make with the test tools: a missing one must fail, not skip
import canopen
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from protocol_strategies import statusword

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import frames
from arcdrive.protocol.can.files import dbc_path, eds_path

DB = cantools.database.load_file(str(dbc_path()))
RPDO = DB.get_message_by_name("RPDO1_Node1")
TPDO = DB.get_message_by_name("TPDO1_Node1")
EMCY = DB.get_message_by_name("EMCY_Node1")
CASES = settings(max_examples=1000, deadline=None)


def test_dbc_ids_and_lengths():
    assert DB.get_message_by_name("SYNC").frame_id == frames.SYNC_COB_ID
    assert (RPDO.frame_id, RPDO.length) == (frames.rpdo1_id(1), frames.RPDO1.size)
    assert (TPDO.frame_id, TPDO.length) == (frames.tpdo1_id(1), frames.TPDO1.size)
    assert (EMCY.frame_id, EMCY.length) == (frames.emcy_id(1), frames.EMCY.size)


commands = st.builds(m.DriveCommand, st.integers(0, 0xFFFF), st.integers(0, 0xFFFF),
                     st.integers(-100_000_000, 100_000_000).map(lambda k: k / 1e6))
feedback = st.builds(m.DriveFeedback, st.integers(0, 0xFFFF), statusword(),
                     st.integers(-10_000_000, 10_000_000))


@CASES
@given(commands)
def test_rpdo1_python_to_cantools_and_back(cmd):
    data = frames.encode_rpdo1(cmd)
    raw = RPDO.decode(data, scaling=False)
    assert raw == {"Controlword": cmd.controlword, "TargetVoltage": round(cmd.u_v * 1e6),
                   "Sequence": cmd.seq}
    assert RPDO.encode(raw, scaling=False) == data
    scaled = {"Controlword": cmd.controlword, "TargetVoltage": cmd.u_v, "Sequence": cmd.seq}
    assert RPDO.encode(scaled) == data  # cantools rounds the scaled value to the same µV
    assert frames.decode_rpdo1(RPDO.encode(scaled)) == cmd


@CASES
@given(feedback)
def test_tpdo1_python_to_cantools_and_back(fb):
    data = frames.encode_tpdo1(fb)
    raw = TPDO.decode(data, scaling=False)
    assert raw == {"Statusword": fb.statusword, "PositionActual": fb.position_counts,
                   "SequenceEcho": fb.seq}
    assert frames.decode_tpdo1(TPDO.encode(raw, scaling=False)) == fb
    assert TPDO.decode(data)["PositionActual"] == pytest.approx(fb.y_m, abs=1e-12)


@CASES
@given(st.integers(0, 0xFFFF), st.integers(0, 0xFF), st.binary(min_size=5, max_size=5))
def test_emcy_python_to_cantools_and_back(code, register, vendor):
    data = frames.encode_emcy(frames.Emergency(code, register, vendor))
    raw = EMCY.decode(data, scaling=False)
    assert (raw["ErrorCode"], raw["ErrorRegister"]) == (code, register)
    assert raw["Vendor"] == int.from_bytes(vendor, "little")
    assert EMCY.encode(raw, scaling=False) == data


@pytest.fixture(scope="module")
def od():
    return canopen.import_od(str(eds_path()), node_id=3)


def test_eds_holds_the_required_objects(od):
    for index in (0x1000, 0x1001, 0x1018, 0x1400, 0x1600, 0x1800, 0x1A00, 0x6040, 0x6041,
                  0x6060, 0x6061, 0x6064, 0x6071, 0x2100, 0x2101, 0x2102,
                  0x2110, 0x2111, 0x2112, 0x2113, 0x2114):
        assert index in od, f"0x{index:04X} missing"
    assert od[0x6060].default == 10  # cyclic synchronous torque-style mode
    assert od[0x1000].default & 0xFFFF == 402
    for index, unit in ((0x2100, "(uV)"), (0x2110, "(um)"), (0x2111, "(um)"),
                        (0x2112, "(nm per count)"), (0x2113, "(uV)"), (0x2114, "(us)")):
        assert unit in od[index].name


_SIZES = {16: "H", 32: "i"}


def _mapping_format(od, mapping_index):
    record = od[mapping_index]
    n = record[0].default
    fmt = "<"
    for sub in range(1, n + 1):
        value = record[sub].default
        index, bits = value >> 16, value & 0xFF
        var = od[index]
        assert var.pdo_mappable, f"0x{index:04X} mapped but not mappable"
        signed = var.data_type in (0x2, 0x3, 0x4)
        fmt += _SIZES[bits] if signed else _SIZES[bits].upper()
    return fmt


def test_eds_pdo_mapping_matches_the_struct_layouts(od):
    assert struct.calcsize(_mapping_format(od, 0x1600)) == frames.RPDO1.size
    assert _mapping_format(od, 0x1600) == frames.RPDO1.format
    assert _mapping_format(od, 0x1A00) == frames.TPDO1.format
    assert od[0x1400][1].default == frames.rpdo1_id(3)
    assert od[0x1800][1].default == frames.tpdo1_id(3)
    assert od[0x1400][2].default == od[0x1800][2].default == 1  # synchronous, every SYNC
    assert od[0x1005].default == frames.SYNC_COB_ID
    assert od[0x1014].default == frames.emcy_id(3)
    assert od[0x6071].data_type == 0x3 and od[0x2100].data_type == 0x4

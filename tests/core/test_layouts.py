"""The core's array layouts (``segslip._core.layouts``): the generated constants are the
slots the tables say, and every table field is read by the records above the core.

Independent route: the slot numbers written out by hand from docs/extending.md's
description (one column after another, each ``width`` slots), and the fields of
``StrideResult`` as its dataclass declares them.
"""

import dataclasses

from segslip._core import fixedpoint as fp
from segslip._core import layouts
from segslip._core import stance as st
from segslip.stride_map import DERIVED_FIELDS, OK_FIELDS, REACHED_FIELDS, STRIDE_FIELDS, StrideResult


def test_constants_are_consecutive_slots_of_each_table():
    for prefix, (table, length) in layouts.TABLES.items():
        start = 0
        for column in table:
            assert getattr(layouts, prefix + column.name) == start, (prefix, column.name)
            start += column.width
        assert getattr(layouts, length) == start


def test_the_known_slots():
    """A few slots spelled out: the output vector's length is part of the public
    ``fixed_point_batch`` result (``stride_out``), so it must not move by accident."""
    assert (st.O_STATUS, st.O_APEX_HEIGHT, st.O_TOUCHDOWN, st.O_LIFTOFF, st.O_JACOBIAN, st.O_MOBILITY_INTEGRAL,
            st.N_OUT) == (0, 1, 16, 20, 28, 40, 44)
    assert (fp.S_COUNTS, fp.N_SUMMARY, fp.R_SPEED_MISMATCH, fp.N_ROOT_COLS) == (6, 15, 8, 9)
    assert (layouts.B_XL, layouts.B_RL, layouts.B_DL, layouts.B_XH, layouts.B_RH, layouts.B_DH) == tuple(range(6))
    assert (st.T_TIME, st.T_STATE, st.T_GROUND, st.N_TRAJ_COLS) == (0, 1, 5, 6)


def test_every_table_field_is_a_record_field_and_a_dataset_variable():
    record = {item.name for item in dataclasses.fields(StrideResult)}
    table = {column.field for column in layouts.STRIDE_OUTPUTS if column.field}
    assert table <= record
    assert {name for name, _ in OK_FIELDS + REACHED_FIELDS} == table
    assert table | set(DERIVED_FIELDS) | {"steps"} == set(STRIDE_FIELDS)


def test_columns_are_well_formed():
    for table, _ in layouts.TABLES.values():
        names = [column.name for column in table]
        assert len(names) == len(set(names))
        for column in table:
            assert column.width >= 1 and column.description
            assert column.when in ("ok", "reached") and column.per in ("any", "knee")
            if column.field:
                assert column.width == 1, column.name

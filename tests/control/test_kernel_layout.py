"""The kernels' buffer layouts: every block in its place, none overlapping, the totals as documented.

numba does not check bounds (except under NUMBA_BOUNDSCHECK=1, test_bounds_checked_run.py), so
an overlap between two blocks of a buffer would corrupt it silently: these are checked here.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import numpy as np
import pytest

from cosmos_lang.control import avoidance_kernel as A
from cosmos_lang.control import compliance_kernel as CK
from cosmos_lang.control import kernel_layout as K
from cosmos_lang.control import servo_kernel as SK
from cosmos_lang.control import so3_kernel as SO3
from cosmos_lang.control.buffer_layout import Layout

n, m, SPACE, TWIST = K.N_JOINTS, K.TASK, K.SPACE, K.TWIST

# (module, prefix of its offset constants, the layout they index, the name of its size constant)
LAYOUTS = [
    (K, "T_", K.TERMS, "TERMS_SIZE"),
    (K, "P_", K.PARAMS, "PARAMS_SIZE"),
    (K, "R_", K.ROW, "ROW_SIZE"),
    (K, "C_", K.COMPLIANCE, "COMPLIANCE_SIZE"),
    (K, "S_", K.STATE, "STATE_SIZE"),
    (K, "O_", K.OUT, "OUT_SIZE"),
    (SK, "W_", SK.WORK, "WORK_SIZE"),
    (SO3, "E_", SO3.ESTIMATE, "ESTIMATE_SIZE"),
    (CK, "SN_", CK.SENSE, "SENSE_SIZE"),
    (CK, "EX_", CK.EXTERNAL, "EXTERNAL_SIZE"),
    (CK, "FA_", CK.FORCE_AXES, "FORCE_AXES_SIZE"),
    (A, "CAP_", A.CAPSULE, "CAP_SIZE"),
    (A, "PR_", A.PRIMITIVE, "PR_SIZE"),
    (A, "OB_", A.OBSTACLE, "OB_SIZE"),
    (A, "PA_", A.PAIR, "PAIR_SIZE"),
]
IDS = [layout.name for _, _, layout, _ in LAYOUTS]


@pytest.mark.parametrize("module, prefix, layout, size_name", LAYOUTS, ids=IDS)
def test_blocks_tile_their_buffer_without_overlap(module, prefix, layout, size_name):
    blocks = sorted(layout.blocks, key=lambda b: b.offset)
    assert blocks[0].offset == 0
    for before, after in zip(blocks, blocks[1:]):
        assert after.offset == before.stop, f"{layout.name}: a gap or an overlap between {before.name} and {after.name}"
    for a, b in itertools.combinations(blocks, 2):
        assert a.stop <= b.offset or b.stop <= a.offset, f"{layout.name}: {a.name} overlaps {b.name}"
    assert getattr(module, size_name) == layout.size == blocks[-1].stop == sum(b.size for b in blocks)


@pytest.mark.parametrize("module, prefix, layout, size_name", LAYOUTS, ids=IDS)
def test_every_offset_constant_is_the_offset_of_its_own_block(module, prefix, layout, size_name):
    """No offset is typed by hand beside the layout: each constant names one block, each block has one."""
    constants = {name: value for name, value in vars(module).items() if name.startswith(prefix) and name != size_name}
    assert sorted(constants.values()) == sorted(b.offset for b in layout.blocks if b.size > 0)
    assert len(set(constants.values())) == len(constants)


def test_the_exchanged_buffers_hold_what_their_docstring_says():
    """The totals from the named sizes (n joints, m = 6 task rows at most, 3-space, 6-vectors)."""
    assert K.TERMS_SIZE == TWIST * n + n * m + n * n * n + n + n * n + n * n + n + 2 * SPACE + n + SPACE + SPACE * SPACE + SPACE * n * n + m * m
    assert K.PARAMS_SIZE == 3 * m + 2 + 5 * n + 2 + 4 + 2 + SPACE + SPACE * SPACE + SPACE + SPACE + 3
    assert K.ROW_SIZE == SPACE + SPACE * SPACE + 2 * TWIST + 3
    assert K.COMPLIANCE_SIZE == SPACE + SPACE * SPACE + 1 + 6 * TWIST + 6
    assert K.STATE_SIZE == 5 * TWIST + 1 + 2 * K.N_JOINTS + 2 * TWIST
    assert K.OUT_SIZE == 5 * n + TWIST + m + SPACE + SPACE * SPACE + 3 * TWIST
    assert A.PAIR_SIZE == 6 + n + 2 * SPACE


@pytest.mark.skipif(K.N_JOINTS != 6, reason="the PUMA 560's sizes")
def test_the_puma_layout_is_the_one_the_offsets_were_typed_for():
    """For n = 6 the allocator reproduces the hand-typed layout it replaced, offset for offset, with the Coulomb slew
    (6 params) and its state (12) added, and the force axes' time in contact and the velocity their limits watch (12
    state, at the end; 1 param, the limits' filter)."""
    assert (K.TERMS_SIZE, K.PARAMS_SIZE, K.ROW_SIZE, K.COMPLIANCE_SIZE, K.STATE_SIZE, K.OUT_SIZE) == (540, 79, 27, 55, 55, 72)
    assert (K.T_Q, K.T_H, K.T_LAM, K.P_TAULIM, K.P_DECOUPLE, K.C_VLIM, K.O_WRENCH_WORLD) == (72, 396, 504, 46, 77, 43, 66)
    assert (SO3.ESTIMATE_SIZE, CK.SENSE_SIZE, CK.EXTERNAL_SIZE, CK.FORCE_AXES_SIZE) == (18, 24, 66, 138)


def test_the_orders_the_runtime_relies_on():
    assert K.O_TAU == 0  # servo_loop steps the plant with out[:n]
    assert K.O_WRENCH_WORLD + TWIST == K.OUT_SIZE  # segment_runner checks out[: O_WRENCH_WORLD + 6] is finite
    assert K.R_A == K.R_V + TWIST  # row[R_V : R_A + 6] is the whole motion (velocity and acceleration)


def test_the_servo_nests_each_helpers_scratch_whole():
    work = SK.WORK
    for block, size in [
        ("estimate_pose scratch", SO3.ESTIMATE_SIZE),
        ("sense_wrench scratch", CK.SENSE_SIZE),
        ("external_force_decoupling scratch", CK.EXTERNAL_SIZE),
        ("force_axes_decoupling scratch", CK.FORCE_AXES_SIZE),
    ]:
        assert work[block].size == size


KERNEL_SOURCES = ["servo_kernel.py", "compliance_kernel.py", "so3_kernel.py", "parameter_kernel.py", "avoidance_kernel.py"]


@pytest.mark.parametrize("name", KERNEL_SOURCES)
def test_kernels_slice_buffers_only_at_named_offsets(name):
    """A literal slice like work[273:291] is what the allocator replaced: none may come back."""
    source = (Path(K.__file__).parent / name).read_text(encoding="utf-8")
    code = "\n".join(line.split("#")[0] for line in source.splitlines() if not line.lstrip().startswith(('"', "'")))
    assert not re.findall(r"\[\s*\d+\s*:\s*\d+\s*\]", code)


def test_layout_refuses_a_duplicate_name_and_a_bad_shape():
    layout = Layout("probe")
    assert layout.add("a", 2, 3) == 0 and layout.add("b") == 6 and layout.size == 7
    np.testing.assert_array_equal(layout["a"].view(np.arange(7.0)), [[0, 1, 2], [3, 4, 5]])
    assert layout["b"].view(np.arange(7.0)) == 6.0
    with pytest.raises(ValueError, match="already"):
        layout.add("a", 1)
    with pytest.raises(ValueError, match="non-negative ints"):
        layout.add("c", -1)
    with pytest.raises(ValueError, match="non-negative ints"):
        layout.add("d", 2.0)

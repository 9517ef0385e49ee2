"""The kernels' buffer layouts: every block in its place, none overlapping, the totals as documented.

numba does not check bounds (except under NUMBA_BOUNDSCHECK=1, test_bounds_checked_run.py), so
an overlap between two blocks of a buffer would corrupt it silently: these are checked here.
"""

from __future__ import annotations

import dataclasses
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

m, SPACE, TWIST = K.TASK, K.SPACE, K.TWIST
JOINTS = range(1, 10)  # the layouts are checked for arms of 1 to 9 joints (the PUMA's 6 and the Panda's 7 among them)


def layouts(n: int):
    """(name, layout) of every buffer of an n-joint arm."""
    L = K.for_joints(n)
    return [("terms", L.TERMS), ("params", L.PARAMS), ("row", K.ROW), ("compliance", K.COMPLIANCE), ("state", L.STATE),
            ("out", L.OUT), ("servo work", SK.work_layout(n)), ("estimate", SO3.ESTIMATE), ("sense", CK.SENSE),
            ("external", CK.EXTERNAL), ("force axes", CK.FORCE_AXES), ("capsule", A.CAPSULE), ("primitive", A.PRIMITIVE),
            ("obstacle", A.OBSTACLE), ("pair", A.PAIR)]


@pytest.mark.parametrize("n", JOINTS)
def test_blocks_tile_their_buffer_without_overlap(n):
    for name, layout in layouts(n):
        blocks = sorted(layout.blocks, key=lambda b: b.offset)
        assert blocks[0].offset == 0, name
        for before, after in zip(blocks, blocks[1:]):
            assert after.offset == before.stop, f"{name}: a gap or an overlap between {before.name} and {after.name}"
        for a, b in itertools.combinations(blocks, 2):
            assert a.size == 0 or b.size == 0 or a.stop <= b.offset or b.stop <= a.offset, f"{name}: {a.name} overlaps {b.name}"
        assert layout.size == blocks[-1].stop == sum(b.size for b in blocks)


# (module, prefix of its offset constants, the layout of n joints they index)
FIXED = [
    (K, "T_", lambda n: K.for_joints(n).TERMS), (K, "P_", lambda n: K.for_joints(n).PARAMS),
    (K, "S_", lambda n: K.for_joints(n).STATE), (K, "O_", lambda n: K.for_joints(n).OUT),
    (K, "R_", lambda n: K.ROW), (K, "C_", lambda n: K.COMPLIANCE), (SK, "W_", SK.work_layout),
    (SO3, "E_", lambda n: SO3.ESTIMATE), (CK, "SN_", lambda n: CK.SENSE), (CK, "EX_", lambda n: CK.EXTERNAL),
    (CK, "FA_", lambda n: CK.FORCE_AXES), (A, "CAP_", lambda n: A.CAPSULE), (A, "PR_", lambda n: A.PRIMITIVE),
    (A, "OB_", lambda n: A.OBSTACLE), (A, "PA_", lambda n: A.PAIR),
]


@pytest.mark.parametrize("module, prefix, layout_of", FIXED, ids=[f"{m.__name__.split('.')[-1]}:{p}" for m, p, _ in FIXED])
@pytest.mark.parametrize("n", JOINTS)
def test_every_offset_constant_is_the_offset_of_its_own_block_for_every_n(module, prefix, layout_of, n):
    """No offset is typed by hand beside the layout: each module constant names one block, at the same offset
    whatever the joint count; the blocks the constants do not name are the JointLayout's (below)."""
    constants = {name: value for name, value in vars(module).items()
                 if name.startswith(prefix) and isinstance(value, int) and not name.endswith("SIZE")}
    offsets = {b.offset for b in layout_of(n).blocks}
    assert set(constants.values()) <= offsets, sorted(set(constants.values()) - offsets)
    assert len(set(constants.values())) == len(constants)


@pytest.mark.parametrize("n", JOINTS)
def test_the_joint_layout_names_every_other_block_and_hands_its_offsets_to_the_kernels(n):
    L = K.for_joints(n)
    named = {getattr(K, name) for name in vars(K) if name[:2] in ("T_", "P_", "S_", "O_") and isinstance(getattr(K, name), int)}
    for layout in (L.TERMS, L.PARAMS, L.STATE, L.OUT):
        blocks = {b.offset for b in layout.blocks}
        own = {getattr(L, f.name) for f in dataclasses.fields(L) if f.name[:2] == layout.name[0].upper() + "_"}
        assert blocks == (named & blocks) | own, layout.name
    assert L.offsets.dtype == np.int64 and list(L.offsets) == [getattr(L, name) for name in K.KERNEL_OFFSETS]
    assert [getattr(K, f"I_{name}") for name in K.KERNEL_OFFSETS[1:]] == list(range(1, len(K.KERNEL_OFFSETS))) and K.I_N == 0
    work = SK.work_layout(n)
    joint_blocks = [b.name for b in work.blocks if b.offset > SK.W_QDD0]
    assert list(SK.WORK_JOINT_BLOCKS) == joint_blocks  # the servo binds every joint block of its work after the first
    assert K.joints_of_terms(L.TERMS_SIZE) == n


@pytest.mark.parametrize("n", JOINTS)
def test_the_exchanged_buffers_hold_what_their_docstring_says(n):
    """The totals from the named sizes (n joints, m = 6 task rows at most, 3-space, 6-vectors)."""
    L = K.for_joints(n)
    assert L.TERMS_SIZE == TWIST * n + n * m + n * n * n + n + n * n + n * n + n + 2 * SPACE + n + SPACE + SPACE * SPACE + SPACE * n * n + m * m
    assert L.PARAMS_SIZE == 3 * m + 2 + 8 * n + 2 + 4 + 2 + SPACE + SPACE * SPACE + SPACE + SPACE + 3 + 4 + 1  # + the free gate
    assert K.ROW_SIZE == SPACE + SPACE * SPACE + 2 * TWIST + 3
    assert K.COMPLIANCE_SIZE == SPACE + SPACE * SPACE + 1 + 6 * TWIST + 6
    assert L.STATE_SIZE == 5 * TWIST + 1 + 2 * n + 2 * TWIST
    assert L.OUT_SIZE == 5 * n + TWIST + m + SPACE + SPACE * SPACE + 3 * TWIST
    assert A.pair_size(n) == 6 + n + 2 * SPACE


def test_the_puma_s_buffers_are_the_sizes_they_were():
    """For n = 6 the buffers hold what they held when their blocks were laid out for the PUMA alone (reordered since:
    the blocks that do not depend on n first), the params with the null space's joint limits added (4 + 2 n), the
    force axes' free gate (1) and each joint's Coulomb smoothing (n)."""
    L = K.for_joints(6)
    assert (L.TERMS_SIZE, L.PARAMS_SIZE, K.ROW_SIZE, K.COMPLIANCE_SIZE, L.STATE_SIZE, L.OUT_SIZE) == (540, 79 + 16 + 1 + 6, 27, 55, 55, 72)
    assert (SO3.estimate_scratch_size(6), CK.SENSE_SIZE, CK.EXTERNAL_SIZE, CK.force_axes_scratch_size(6)) == (18, 24, 66, 138)


@pytest.mark.parametrize("n", JOINTS)
def test_the_orders_the_runtime_relies_on(n):
    L = K.for_joints(n)
    fixed_out = [b for b in L.OUT.blocks if b.name in ("error", "F_star", "position", "rotation", "wrench_frame", "selection", "wrench_world")]
    assert max(b.stop for b in fixed_out) == K.O_TAU  # the fixed-size blocks first, tau the first joint block
    assert K.R_A == K.R_V + TWIST  # row[R_V : R_A + 6] is the whole motion (velocity and acceleration)


@pytest.mark.parametrize("n", JOINTS)
def test_the_servo_nests_each_helpers_scratch_whole(n):
    work = SK.work_layout(n)
    for block, size in [
        ("estimate_pose scratch", SO3.estimate_scratch_size(n)),
        ("sense_wrench scratch", CK.SENSE_SIZE),
        ("external_force_decoupling scratch", CK.EXTERNAL_SIZE),
        ("force_axes_decoupling scratch", CK.force_axes_scratch_size(n)),
    ]:
        assert work[block].size == size
    assert work["force_axes_decoupling scratch"].stop == work.size  # the kernel slices it to the work's end


def test_an_arm_has_a_joint():
    with pytest.raises(ValueError, match="at least one joint"):
        K.for_joints(0)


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

"""OPW kinematics: published vectors, FK∘IK round trips, completeness, fixed branch meaning,
agreement with the URDF chain, and the numba kernel against the numpy reference."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpcell.core import se3
from fpcell.kinematics import opw
from fpcell.kinematics.branches import wrap
from fpcell.kinematics.singularity import opw_measures
from urdf_fixtures import OTHER_PARAMS, ROBOTS, random_q, robot_chain

ROBOT_NAMES = sorted(ROBOTS)
KR6 = ROBOTS["kr6_r700_sixx"].params
KR210 = ROBOTS["kr210_r2700_2"].params
IRB6700 = ROBOTS["irb6700_200_260"].params
d2r = np.deg2rad


def fk1(params, q_deg):
    return opw.fk(params, d2r([q_deg]))[0]


def quat_xyzw(T):
    return se3.quat_xyzw_from_wxyz(se3.quat_wxyz_from_R(T[:3, :3]))


def assert_same_rotation_quat(T, q_xyzw, tol):
    q = quat_xyzw(T)
    q_ref = np.asarray(q_xyzw) / np.linalg.norm(q_xyzw)
    assert min(np.abs(q - q_ref).max(), np.abs(q + q_ref).max()) < tol


def assert_round_trip(params, T, Q, tol=1e-9):
    """Every returned (non-NaN) branch reaches its pose to tol m and tol rad."""
    n, b = Q.shape[:2]
    ok = ~np.isnan(Q).any(axis=-1)
    T_back = opw.fk(params, Q[ok])
    dp, dr = se3.pose_error(T_back, np.broadcast_to(T[:, None], (n, b, 4, 4))[ok])
    assert dp.max() < tol and dr.max() < tol, (dp.max(), dr.max())


def q_from_theta(params, theta):
    """Joint values (N, 6) from internal OPW angles (N, 6)."""
    return np.array(params.signs) * (theta + np.array(params.offsets))


def regular(params, q, eps):
    m = opw_measures(params, q)
    return (m.wrist > eps) & (m.elbow > eps) & (m.shoulder > eps)


# ---- published vectors (reference/kinematics.md §3) ----------------------------------------

def test_3a_kr6_at_0_2_rad():
    T = opw.fk(KR6, np.full((1, 6), 0.2))[0]
    R_ref = [[-0.5965795, 0.000371195, 0.8025539], [-0.2724458, 0.9405218, -0.202958],
             [-0.7548948, -0.3397331, -0.5609949]]
    np.testing.assert_allclose(T[:3, 3], [0.7341169, -0.1520347, 0.182639], atol=1e-6)
    np.testing.assert_allclose(T[:3, :3], R_ref, atol=1e-6)


def test_3b_irb2600():
    p = OTHER_PARAMS["irb2600_12_165"]
    T = fk1(p, [0, 45, 0, 0, 0, 0])
    np.testing.assert_allclose(T[:3, 3], [1.3485459941112, 0, 0.399038059222874], atol=1e-7)
    s = math.sqrt(0.5)
    np.testing.assert_allclose(T[:3, :3], [[-s, 0, s], [0, 1, 0], [-s, 0, -s]], atol=1e-7)
    T = fk1(p, [45, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(T[:3, 3], [0.7283199846221441, 0.728319984622144, 1.26], atol=1e-7)
    np.testing.assert_allclose(T[:3, :3], [[0, -s, s], [0, s, s], [-1, 0, 0]], atol=1e-7)


def test_3b_irb4600_wrist_singular_pose():
    """The published (rounded) pose is q = [45°, 0, …]: θ5 = 0; every solution must FK back."""
    p = OTHER_PARAMS["irb4600_60_205"]
    T = se3.make_T([[3.46e-12, -0.7071068, 0.7071068], [3.46e-12, 0.7071068, 0.7071068], [-1, 0, 4.9e-12]],
                   [0.898025612106916, 0.898025612106915, 1.57])[None]
    Q = opw.ik(p, T)
    assert np.isfinite(Q).all()
    assert_round_trip(p, T, Q, tol=1e-6)  # the input rotation is only given to 7 digits
    assert np.isclose(Q[:, :, 0], d2r(45)).any()


def test_3c_kr6_kuka_signs():
    T = fk1(KR6, [0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(T[:3, 3], [0.785, 0, 0.435], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], se3.rot_y(np.pi / 2), atol=1e-12)
    T = opw.fk(KR6, [[np.pi / 2, 0, 0, 0.3, 0, 0.2]])[0]
    np.testing.assert_allclose(T[:3, 3], [0, -0.785, 0.435], atol=1e-12)
    R_ref = se3.rot_z(-np.pi / 2) @ se3.rot_y(np.pi / 2) @ se3.rot_z(-0.3) @ se3.rot_z(-0.2)
    np.testing.assert_allclose(T[:3, :3], R_ref, atol=1e-12)


CASES_3D = {  # id: (params, joints deg, translation, quaternion xyzw, the 8 IK solutions deg)
    0: (OTHER_PARAMS["irb2400_10"], [22, -160, 1, -21, -176, -173],
        [-0.7584719088001908, -0.304150795323862, 0.06149625856016668],
        [0.84129521737246, -0.03699672829778175, 0.4843341438615104, -0.2372214923050252],
        [[-158, 70.286261, 20.041611, -1.581281, 64.945401, 28.623073],
         [-158, 175.925277, -179.766003, -4.010737, 159.058772, 24.206691],
         [22, -160, 1, 159, 176, 7],
         [22, -75.028949, -160.724392, 178.547584, 99.508559, 27.713308],
         [-158, 70.286261, 20.041611, 178.418719, -64.945401, -151.376927],
         [-158, 175.925277, -179.766003, 175.989263, -159.058772, -155.793309],
         [22, -160, 1, -21, -176, -173],
         [22, -75.028949, -160.724392, -1.452416, -99.508559, -152.286692]]),
    1024: (KR6, [99, 124, 49, -169, -55, 82],
           [0.07565099601195059, 0.5575736330449641, 0.1178882891250586],
           [-0.3665459409396786, -0.03925092185870406, -0.03129571915410764, 0.9290446793758171],
           [[-81, 2.772624, 65.166491, -170.060634, 115.10386, -87.386381],
            [-81, 67.442447, -54.211754, -169.717916, 61.123871, -96.64487],
            [99, 124, 49, 11, 55, -98],
            [99, 170.989165, -38.045263, 9.020319, 94.499233, -90.92478],
            [-81, 2.772624, 65.166491, 9.939366, -115.10386, 92.613619],
            [-81, 67.442447, -54.211754, 10.282084, -61.123871, 83.35513],
            [99, 124, 49, -169, -55, 82],
            [99, 170.989165, -38.045263, -170.979681, -94.499233, 89.07522]]),
}


@pytest.mark.parametrize("case", sorted(CASES_3D))
@pytest.mark.parametrize("solver", [opw.ik, opw.ik_numpy])
def test_3d_cases_all_eight_solutions(case, solver):
    params, q_deg, xyz, quat, sols_deg = CASES_3D[case]
    T = fk1(params, q_deg)
    np.testing.assert_allclose(T[:3, 3], xyz, atol=1e-12)
    assert_same_rotation_quat(T, quat, 1e-12)
    Q = solver(params, T[None])[0]
    # the table has 6 decimals in degrees; same order, angles compared modulo 360°
    assert np.abs(np.rad2deg(wrap(Q - d2r(sols_deg)))).max() < 2e-6


E3 = [  # robot, q (controller deg), tool0 xyz (m, 5 decimals), quaternion xyzw (6 decimals)
    ("kr210_r2700_2", [0, 0, 0, 0, 0, 0], [2.915, 0, 0.760], [0, 0.707107, 0, 0.707107]),
    ("kr210_r2700_2", [0, -90, 90, 0, 0, 0], [1.765, 0, 1.910], [0, 0.707107, 0, 0.707107]),
    ("kr210_r2700_2", [0, -90, 90, 0, 90, 0], [1.550, 0, 1.695], [0, 1, 0, 0]),
    ("kr210_r2700_2", [30, -60, 100, 20, 45, -60], [1.65247, -1.01409, 0.73766],
     [0.612747, 0.778656, -0.112546, 0.074629]),
    ("irb6700_200_260", [0, 0, 0, 0, 0, 0], [1.6625, 0, 2.105], [0, 0.707107, 0, 0.707107]),
    ("irb6700_200_260", [0, 0, 0, 0, 90, 0], [1.4625, 0, 1.905], [0, 1, 0, 0]),
    ("irb6700_200_260", [30, 20, -10, 20, 45, -60], [1.69127, 1.03231, 1.68029],
     [-0.607437, 0.720831, 0.072133, 0.325912]),
]


@pytest.mark.parametrize("name, q_deg, xyz, quat", E3)
def test_3e_reference_fk(name, q_deg, xyz, quat, tmp_path):
    for T in (fk1(ROBOTS[name].params, q_deg), robot_chain(tmp_path, name).fk(d2r([q_deg]))[0]):
        np.testing.assert_allclose(T[:3, 3], xyz, atol=6e-6)
        assert_same_rotation_quat(T, quat, 1.5e-6)


# ---- round trips and completeness ---------------------------------------------------------

@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_fk_ik_round_trip_10k(name):
    params = ROBOTS[name].params
    T = opw.fk(params, random_q(np.random.default_rng(1), 10_000))
    Q = opw.ik(params, T)
    assert (~np.isnan(Q).any(axis=-1)).sum(axis=1).min() >= 1
    assert_round_trip(params, T, Q)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_completeness_10k(name):
    """The joint vector a pose was made from is among the 8 branches (away from singularities)."""
    params = ROBOTS[name].params
    q = random_q(np.random.default_rng(2), 10_000)
    q = q[regular(params, q, 1e-4)]
    Q = opw.ik(params, opw.fk(params, q))
    err = np.nan_to_num(np.abs(wrap(Q - q[:, None])).max(axis=-1), nan=np.inf).min(axis=1)
    assert err.max() < 1e-9


joint_vectors = st.lists(st.floats(-np.pi, np.pi, allow_nan=False), min_size=6, max_size=6)


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(ROBOT_NAMES), q=joint_vectors)
def test_fk_ik_round_trip_hypothesis(name, q):
    params = ROBOTS[name].params
    q = np.array([q])
    T = opw.fk(params, q)
    Q = opw.ik(params, T)
    assert_round_trip(params, T, Q)
    if regular(params, q, 1e-4)[0]:  # completeness, away from singularities
        assert np.nanmin(np.abs(wrap(Q[0] - q)).max(axis=-1)) < 1e-9


@settings(max_examples=30, deadline=None)
@given(name=st.sampled_from(ROBOT_NAMES), seed=st.integers(0, 2 ** 32 - 1))
def test_fk_ik_round_trip_seeds(name, seed):
    params = ROBOTS[name].params
    T = opw.fk(params, random_q(np.random.default_rng(seed), 200))
    assert_round_trip(params, T, opw.ik(params, T))


# ---- branch meaning, singular and unreachable poses --------------------------------------

@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_branch_index_has_fixed_meaning(name):
    """b = 4·w + 2·s + e: wrist flip w (θ5 < 0), shoulder back s, elbow e (θ3 + ψ3 < 0)."""
    params = ROBOTS[name].params
    q = random_q(np.random.default_rng(3), 2000)
    q = q[regular(params, q, 1e-3)]
    th = opw.internal_angles(params, q)
    c = opw.wrist_centre(params, th)
    back = np.cos(th[:, 0]) * c[:, 0] + np.sin(th[:, 0]) * c[:, 1] < 0  # wrist centre behind axis 1
    elbow = wrap(th[:, 2] + math.atan2(params.a2, params.c3)) < 0
    flip = np.sin(th[:, 4]) < 0
    expected = 4 * flip + 2 * back + elbow
    Q = opw.ik(params, opw.fk(params, q))
    err = np.nan_to_num(np.abs(wrap(Q - q[:, None])).max(axis=-1), nan=np.inf)
    np.testing.assert_array_equal(err.argmin(axis=1), expected)
    # flips: (θ4 + π, −θ5, θ6 + π) in internal angles
    ok = ~np.isnan(Q[:, 0, 0])
    t_a = opw.internal_angles(params, Q[ok, 0])
    t_b = opw.internal_angles(params, Q[ok, 4])
    same = [0, 1, 2, 3, 5]
    np.testing.assert_allclose(wrap(t_b[:, same] - t_a[:, same] - [0, 0, 0, np.pi, np.pi]), 0, atol=1e-9)
    np.testing.assert_allclose(t_b[:, 4], -t_a[:, 4], atol=1e-9)


@pytest.mark.parametrize("solver", [opw.ik, opw.ik_numpy])
@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_wrist_singularity_is_deterministic(name, solver):
    """θ5 = 0: θ4 = 0 in branches 0–3 and θ4 + θ6 all in θ6; any θ4/θ6 split gives the same answer."""
    params = ROBOTS[name].params
    th = np.array([[0.3, -0.4, 1.6, 0.9, 0.0, -0.4], [0.3, -0.4, 1.6, 0.2, 0.0, 0.3]])  # θ4 + θ6 = 0.5
    q = q_from_theta(params, th)
    T = opw.fk(params, q)
    np.testing.assert_allclose(T[0], T[1], atol=1e-12)
    Q = solver(params, T)
    assert_round_trip(params, T, Q)
    np.testing.assert_allclose(Q[0], Q[1], atol=1e-9)
    th_back = opw.internal_angles(params, Q[0, :4])
    singular = np.abs(np.sin(th_back[:, 4])) < 1e-9
    assert singular[0]  # the branch the pose was made from
    np.testing.assert_allclose(th_back[singular, 3], 0.0, atol=1e-12)
    np.testing.assert_allclose(th_back[0, [4, 5]], [0.0, 0.5], atol=1e-12)


def test_unreachable_and_partially_reachable():
    params = KR210
    T = np.tile(np.eye(4), (2, 1, 1))
    T[0, :3, 3] = [4.0, 0.0, 0.6]  # beyond the reach
    # wrist centre at the front reach limit: the back (over-head) branches cannot reach it
    reach = params.a1 + params.c2 + math.hypot(params.a2, params.c3)
    T[1, :3, :3] = se3.rot_y(np.pi / 2)
    T[1, :3, 3] = [reach - params.a1 * 0.5 + params.c4, 0.0, params.c1]
    for solver in (opw.ik, opw.ik_numpy):
        Q = solver(params, T)
        assert np.isnan(Q[0]).all()
        front = [0, 1, 4, 5]
        back = [2, 3, 6, 7]
        assert np.isfinite(Q[1, front]).all() and np.isnan(Q[1, back]).all()
        assert_round_trip(params, T[1:], Q[1:])


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_stretched_and_folded_elbow_poses_are_solved(name):
    """θ3 + ψ3 ∈ {0, π}: the cosines land on ±1 to rounding and must not be lost."""
    params = ROBOTS[name].params
    rng = np.random.default_rng(6)
    th = rng.uniform(-np.pi, np.pi, (10_000, 6))
    th[:, 2] = -math.atan2(params.a2, params.c3) + rng.choice([0.0, np.pi], 10_000)
    q = q_from_theta(params, th)
    assert opw_measures(params, q).elbow.max() < 1e-12
    T = opw.fk(params, q)
    Q = opw.ik(params, T)
    assert np.isfinite(Q[..., 0]).sum(axis=1).min() >= 4
    assert_round_trip(params, T, Q)


# ---- URDF chain, numba kernel vs numpy reference -----------------------------------------

@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_opw_fk_equals_urdf_chain(name, tmp_path):
    chain = robot_chain(tmp_path, name)
    q = random_q(np.random.default_rng(4), 2000)
    np.testing.assert_allclose(chain.fk(q), opw.fk(ROBOTS[name].params, q), atol=1e-9)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_numba_kernel_equals_numpy_reference(name):
    params = ROBOTS[name].params
    rng = np.random.default_rng(5)
    T = opw.fk(params, random_q(rng, 10_000))
    T[:100, :3, 3] *= 3.0  # some unreachable targets
    Q, Q_ref = opw.ik(params, T), opw.ik_numpy(params, T)
    np.testing.assert_array_equal(np.isnan(Q), np.isnan(Q_ref))
    for out in (Q, Q_ref):  # wrapped to (−π, π]
        assert np.nanmin(out) > -np.pi - 1e-15 and np.nanmax(out) <= np.pi + 1e-15
    assert np.isnan(Q[:100]).any() and np.isfinite(Q[100:, 0]).any()
    # equal to rounding where the branch is well conditioned (θ4, θ6 and the acos lose digits
    # near singularities; both still reach the pose there, see the round-trip tests)
    ok = ~np.isnan(Q_ref[..., 0])
    q_ok = Q_ref[ok]
    good = regular(params, q_ok, 1e-3)
    np.testing.assert_allclose(wrap(Q[ok][good] - q_ok[good]), 0.0, atol=1e-12)
    assert good.mean() > 0.99
    assert_round_trip(params, T, Q_ref)


def test_shapes_and_validation():
    Q = opw.ik(KR210, np.eye(4)[None])
    assert Q.shape == (1, 8, 6) and Q.dtype == np.float64
    assert opw.ik(KR210, np.zeros((0, 4, 4))).shape == (0, 8, 6)
    with pytest.raises(ValueError):
        opw.ik(KR210, np.eye(4))
    with pytest.raises(ValueError):
        opw.fk(KR210, np.zeros(6))
    with pytest.raises(ValueError):
        opw.OPWParams(0, 0, 0, 0, 1, 1, 0, offsets=(0,) * 5)
    with pytest.raises(ValueError):
        opw.OPWParams(0, 0, 0, 0, 1, 1, 0, signs=(1, 1, 1, 1, 1, 2))

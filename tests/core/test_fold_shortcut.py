"""A rotational knee closing on its fold: the energy test that ends the stance early
(``events.fold_certain``, docs/model.md "Numerics") decides only what the integration
decides.

Independent routes:
- the barrier it uses is the work of the kernel's own force law from the fold, by
  scipy quadrature (F = -dU/dl);
- from states drawn near the fold, scipy (DOP853 at rtol 1e-12) on the reference's own
  leg model (force by complex step of its potential) reaches the fold first wherever the
  test says the leg folds;
- strides of designs that collapse which the kernel ends ``leg_folded`` reach the fold
  first on scipy with that model, later than the kernel ended them.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

import segslip
from segslip._core import fixedpoint as fpc
from segslip._core import legforce as lf
from segslip._core import events as ev
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters
from segslip.stride_map._reference import reference_leg

# rotational knees with unequal segments (a fold at l_min > 0) and soft springs: the
# designs of the study's collapse region
LEGS = [
    segslip.RotationalKneeLeg(20.0, segment_ratio=0.4, knee_angle=60.0),
    segslip.RotationalKneeLeg(10.0, segment_ratio=0.6, knee_angle=90.0),
    segslip.RotationalKneeLeg(20.0, segment_ratio=1.5, knee_angle=50.0),
    segslip.RotationalKneeLeg(40.0, segment_ratio=2.5, knee_angle=110.0),
]


def _packed(leg):
    return core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES)


@pytest.mark.parametrize("leg", LEGS, ids=lambda leg: f"lambda={leg.segment_ratio}")
def test_barrier_is_the_work_of_the_force_from_the_fold(leg):
    """fold_barrier(l) = integral of F from l_min to l (quadrature of the kernel's force law)."""
    p = _packed(leg)
    l_min = p[lf.P_L_MIN]
    assert l_min > 0.0
    for distance in (1e-3, 1e-2, 0.05, 0.2):
        l = l_min + distance
        # substitution l = l_min + u^2 takes out the 1/sqrt singularity of F at the fold
        work, error = quad(lambda u: lf.leg_force(p, l_min + u * u) * 2.0 * u, 0.0, math.sqrt(distance),
                           epsabs=0.0, epsrel=1e-10, limit=200)
        # 1e-9 relative: the force law clamps cos(phi) at 1 - 1e-15 (phi < 5e-8), and the
        # work of the unclamped force in there, a fixed amount, is 4e-11 of the barrier
        # at 1e-3 from the fold (less further out); quad's own error estimate is <= 3e-10
        assert ev.fold_barrier(p, l) == pytest.approx(work, rel=1e-9)


def _first_event(model, l_min, z, *, stance=False):
    """scipy from hip state z (foot at the origin): "fold" if the leg comes within 1e-10
    of its fold first; else "turned" (l_dot = 0 rising: it stopped closing) or, over a
    whole stance (``stance``), "liftoff" (l = 1 rising); or "ground" (hip at Y = 0)."""

    def rhs(t, s):
        l = math.hypot(s[0], s[1])
        force = model.force(l)
        return [s[2], s[3], force * s[0] / l, force * s[1] / l - 1.0]

    def near_fold(t, s):
        return math.hypot(s[0], s[1]) - l_min - 1e-10

    def turned(t, s):
        return s[0] * s[2] + s[1] * s[3]

    def liftoff(t, s):
        return math.hypot(s[0], s[1]) - 1.0

    def hip_ground(t, s):
        return s[1]

    names = ["fold", "liftoff" if stance else "turned", "ground"]
    events = [near_fold, liftoff if stance else turned, hip_ground]
    for event, direction in zip(events, (-1, 1, -1)):
        event.terminal, event.direction = True, direction
    # rtol 1e-10: which event comes first is decided far above that accuracy (the
    # states drawn are 2x or more from the energy balance, or well inside it)
    solution = solve_ivp(rhs, (0.0, 10.0), z, method="DOP853", rtol=1e-10, atol=1e-13, events=events)
    hit = [i for i in range(3) if solution.t_events[i].size]
    if not hit:
        return "unresolved", math.inf
    first = min(hit, key=lambda i: solution.t_events[i][0])
    return names[first], float(solution.t_events[first][0])


@pytest.mark.parametrize("leg", LEGS, ids=lambda leg: f"lambda={leg.segment_ratio}")
def test_folds_wherever_the_test_says_so(leg):
    """States near the fold, closing with 0.5 to 20 times the barrier's energy: where
    fold_certain holds, scipy reaches the fold first; the draw has states of both kinds."""
    p = _packed(leg)
    model = reference_leg(leg)
    l_min = p[lf.P_L_MIN]
    rng = np.random.default_rng(11)
    g = np.empty(ev.N_EVENTS)
    certain = turned_back = 0
    for _ in range(50):
        distance = 10.0 ** rng.uniform(-7.0, math.log10(ev.FOLD_CHECK_DISTANCE))  # the whole band it is tested in
        l = l_min + distance
        lean = rng.uniform(-1.0, 1.0)  # leg angle from the vertical [rad]
        energy = ev.fold_barrier(p, l) * 10.0 ** rng.uniform(math.log10(0.5), math.log10(20.0))
        closing = math.sqrt(2.0 * energy)
        tangential = rng.uniform(-2.0, 2.0)
        ux, uy = math.sin(lean), math.cos(lean)
        z = np.array([l * ux, l * uy, -closing * ux + tangential * uy, -closing * uy - tangential * ux])
        ev.event_values(z, p, g)
        verdict, _ = _first_event(model, l_min, z)
        if ev.fold_certain(p, z, g):
            certain += 1
            assert verdict == "fold", (distance, energy, tangential, lean)
        elif verdict == "turned":
            turned_back += 1
    assert certain >= 8 and turned_back >= 3  # both sides of the question are in the draw


def test_kernel_folds_only_where_the_reference_folds():
    """Strides of collapsing designs at the leg's tolerances: each one the kernel ends
    ``leg_folded`` reaches its fold first on scipy with the reference's leg model (from
    the same touchdown), and later than the kernel ended it (the energy test cut the
    stance short; the scipy reference stride itself takes ~10^5 steps to underflow there)."""
    out = np.empty(st.N_OUT)
    traj = np.empty((0, st.N_TRAJ_COLS))
    speed, height = 3.0, 1.0
    checked = 0
    for leg in LEGS[:2]:
        p = _packed(leg)
        model = reference_leg(leg)
        lower, upper = fpc.angle_range(height)
        folded = 0
        for angle in np.linspace(lower, upper, 31):
            st.stride_kernel(p, height, speed, angle, out, traj, st.NO_SAMPLES)
            if int(out[st.O_STATUS]) != st.LEG_FOLDED or folded == 3:
                continue
            folded += 1
            fall_time = math.sqrt(2.0 * (height - math.cos(angle)))
            touchdown = np.array([-math.sin(angle), math.cos(angle), speed, -fall_time])
            verdict, fold_time = _first_event(model, p[lf.P_L_MIN], touchdown, stance=True)
            assert verdict == "fold", math.degrees(angle)
            # 1e-9: both locate their ends far better; the early end is ~1e-4 earlier
            assert out[st.O_EVENT_TIME] < fold_time - 1e-9
            checked += 1
    assert checked == 6

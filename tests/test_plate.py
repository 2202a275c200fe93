"""Bogner-Fox-Schmit plate FE (aerowarp.structure.plate) against published, analytic and
independent 1-D results. `pytest -s` prints the tables quoted in docs/plate-fe.md."""
import numpy as np
from scipy.integrate import trapezoid  # numpy 1.x and 2.x alike
import pytest
import scipy.linalg as sla

from aerowarp.structure import ModalModel
from aerowarp.structure.plate import (Isotropic, Orthotropic, PlateFE, PlatePanel, PointMass,
                                      bending_stiffness)

BETA1 = 1.8751040687119611        # first root of cos(b) cosh(b) = -1 (clamped-free beam)


# ---------------------------------------------------------------- independent 1-D references
def beam_fe(L, n, stiff4, stiff2, mass, point=None, n_modes=4):
    """1-D C1 cubic Hermite FE, clamped at 0: strain energy int(stiff4 u''^2 + stiff2 u'^2),
    kinetic int(mass u^2) (+ point mass/rotary inertia at a node). Returns omega (rad/s).

    Written here, apart from the plate code, as the reference for beam-like plates:
    bending (stiff4 = EI, stiff2 = 0) and Vlasov torsion (stiff4 = E Gamma, stiff2 = GJ).
    """
    g, wg = np.polynomial.legendre.leggauss(6)
    r, wg = 0.5 * (g + 1.0), 0.5 * wg
    h = L / n
    N = np.stack([1 - 3 * r**2 + 2 * r**3, h * (r - 2 * r**2 + r**3), 3 * r**2 - 2 * r**3,
                  h * (r**3 - r**2)], -1)
    N1 = np.stack([(6 * r**2 - 6 * r) / h, 1 - 4 * r + 3 * r**2, (6 * r - 6 * r**2) / h,
                   3 * r**2 - 2 * r], -1)
    N2 = np.stack([(12 * r - 6) / h**2, (6 * r - 4) / h, (6 - 12 * r) / h**2, (6 * r - 2) / h], -1)
    nd = 2 * (n + 1)
    K, M = np.zeros((nd, nd)), np.zeros((nd, nd))
    for e in range(n):
        y = (e + r) * h
        s = slice(2 * e, 2 * e + 4)
        K[s, s] += np.einsum("g,gi,gj->ij", wg * h * stiff4(y), N2, N2) \
            + np.einsum("g,gi,gj->ij", wg * h * stiff2(y), N1, N1)
        M[s, s] += np.einsum("g,gi,gj->ij", wg * h * mass(y), N, N)
    if point is not None:                       # (node index, mass, rotary inertia)
        k, m, J = point
        M[2 * k, 2 * k] += m
        M[2 * k + 1, 2 * k + 1] += J
    # eigh(M, K): the largest 1/lambda, accurate to eps relative (no eps * lambda_max loss)
    nf = nd - 2
    mu = sla.eigh(M[2:, 2:], K[2:, 2:], eigvals_only=True, subset_by_index=[nf - n_modes, nf - 1])
    return np.sqrt(1.0 / mu[::-1])


def chord_antisymmetry(fe, w):
    """|w + w(mirrored about mid-chord)| / |w| per mode (0: torsion-like, 2: bending-like)."""
    nx = fe.nx + 1
    W = w.reshape(w.shape[0], -1, nx)
    return np.linalg.norm(W + W[:, :, ::-1], axis=(1, 2)) / np.linalg.norm(W, axis=(1, 2))


# ---------------------------------------------------------------- (a) Leissa square cantilever
LEISSA_CFFF = np.array([3.492, 8.525, 21.43, 27.33, 31.11])   # NASA SP-160 (1969), C-F-F-F, a/b=1


def test_leissa_square_cantilever_convergence():
    """C-F-F-F square plate, nu = 0.3: omega a^2 sqrt(rho h / D) within 1 % of Leissa (1969);
    conforming element: every frequency decreases monotonically under nested refinement."""
    E, nu, h, rho, a = 70e9, 0.3, 0.01, 2700.0, 1.0
    D = E * h**3 / (12 * (1 - nu**2))
    panel = PlatePanel(a, a, a, 0.0, h, Isotropic(E, nu), rho)
    rows = []
    for n in (2, 4, 8, 16):
        om, _ = PlateFE(panel, n, n).solve(5)
        rows.append(om * a**2 * np.sqrt(rho * h / D))
    rows = np.array(rows)
    print("\nC-F-F-F square plate, nu = 0.3: lambda = omega a^2 sqrt(rho h/D)")
    print(f"{'mesh':>7} " + " ".join(f"{'mode ' + str(k + 1):>9}" for k in range(5)))
    for n, r in zip((2, 4, 8, 16), rows):
        print(f"{n:>3}x{n:<3} " + " ".join(f"{v:9.4f}" for v in r))
    print(f"{'Leissa':>7} " + " ".join(f"{v:9.4f}" for v in LEISSA_CFFF))
    err = rows[-1] / LEISSA_CFFF - 1
    print(f"{'error':>7} " + " ".join(f"{100 * v:8.3f}%" for v in err))
    assert np.all(np.abs(err) < 0.01)
    assert np.all(np.diff(rows, axis=0) < 0)


# ---------------------------------------------------------------- (b) narrow strip: beam, torsion
def strip(b, L=1.0, t=0.002, E=70e9, rho=2700.0, **kw):
    return PlatePanel(b, b, L, 0.0, t, Isotropic(E, 0.0), rho, **kw)


def test_strip_first_bending_is_euler_bernoulli():
    """nu = 0: w = f(y) is an exact plate solution, so the strip is an Euler-Bernoulli beam:
    omega_1 = 1.87510^2 sqrt(EI / (m L^4)) (asserted to 1e-4, the brief asks 1 %)."""
    b, L, t, E, rho = 0.1, 1.0, 0.002, 70e9, 2700.0
    om, _ = PlateFE(strip(b), 2, 40).solve(1)
    ref = BETA1**2 * np.sqrt(E * b * t**3 / 12 / (rho * b * t * L**4))
    print(f"\nstrip L/b = 10, first bending: plate {om[0]:.5f}, Euler-Bernoulli {ref:.5f} rad/s, "
          f"error {om[0] / ref - 1:.2e}")
    assert abs(om[0] / ref - 1) < 1e-4


def test_strip_torsion_saint_venant_and_clamp_warping():
    """First torsion of a clamped-free strip (nu = 0, L/b = 10) within 5 % of Saint-Venant,
    omega = pi/(2L) sqrt(GJ/I_p), J = b t^3/3, I_p = rho t b^3/12.

    Kirchhoff theory gives exactly GJ = G b t^3/3 (4 D66 b) for uniform twist, but the
    clamp also holds the spanwise fibres straight (w_y = 0), a warping restraint with
    E Gamma = D22 b^3/12. The plate's excess over Saint-Venant must match that of the
    Vlasov torsion equation (E Gamma th'''' - GJ th'' = I_p omega^2 th, th = th' = 0 at
    the clamp), computed here by an independent 1-D FE, to 5 % of the excess; and the
    plate (a richer field than w = x th(y)) must stay below the Vlasov value.
    """
    b, L, t, E, rho = 0.1, 1.0, 0.002, 70e9, 2700.0
    G = E / 2.0
    GJ, Ip, EG = G * b * t**3 / 3, rho * t * b**3 / 12, E * t**3 * b**3 / 144
    sv = np.pi / (2 * L) * np.sqrt(GJ / Ip)
    vlasov = beam_fe(L, 100, lambda y: EG + 0 * y, lambda y: GJ + 0 * y, lambda y: Ip + 0 * y)[0]
    fe = PlateFE(strip(b), 8, 80)
    om, V = fe.solve(6)
    w, _ = fe.nodal_values(V)
    k = int(np.argmin(chord_antisymmetry(fe, w)))
    print(f"\nstrip L/b = 10, first torsion (mode {k + 1}): plate {om[k]:.4f}, Saint-Venant "
          f"{sv:.4f} ({100 * (om[k] / sv - 1):+.3f} %), Vlasov 1-D {vlasov:.4f} "
          f"({100 * (vlasov / sv - 1):+.3f} %) rad/s")
    assert chord_antisymmetry(fe, w)[k] < 1e-8
    assert abs(om[k] / sv - 1) < 0.05
    assert sv < om[k] < vlasov
    assert abs((om[k] - sv) / (vlasov - sv) - 1) < 0.05


# ---------------------------------------------------------------- (c) orthotropic
def test_orthotropic_with_isotropic_constants_is_isotropic():
    """E1 = E2 = E, G12 = E/(2(1+nu)): D is the isotropic one at any fibre angle, and so are the
    cantilever frequencies."""
    E, nu, t = 70e9, 0.3, 0.01
    iso = Isotropic(E, nu)
    Diso = bending_stiffness(iso, t)
    for ang in (0.0, 17.0, 45.0, 90.0, -63.0):
        ortho = Orthotropic(E, E, E / (2 * (1 + nu)), nu, ang)
        assert np.abs(bending_stiffness(ortho, t) - Diso).max() < 1e-12 * np.abs(Diso).max()
    p_iso = PlatePanel(1.0, 0.6, 1.5, 20.0, t, iso, 2700.0)
    p_ort = PlatePanel(1.0, 0.6, 1.5, 20.0, t, Orthotropic(E, E, E / (2 * (1 + nu)), nu, 33.0),
                       2700.0)
    a, _ = PlateFE(p_iso, 4, 6).solve(4)
    b, _ = PlateFE(p_ort, 4, 6).solve(4)
    assert np.abs(b / a - 1).max() < 1e-10


def test_orthotropic_rotation_preserves_strain_energy():
    """Q_bar(angle) against the tensor rotation done independently: for any strain, the energy
    e^T Q_bar e in x-y axes equals the energy in the material axes."""
    mat0 = Orthotropic(3.151e9, 0.4162e9, 0.4392e9, 0.31, 0.0)
    Q = mat0.material_stiffness()
    rng = np.random.default_rng(1)
    for ang in (30.0, 45.0, 90.0, -71.0):
        Qb = Orthotropic(3.151e9, 0.4162e9, 0.4392e9, 0.31, ang).reduced_stiffness()
        a = np.radians(ang)
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])   # columns: axes 1, 2
        for _ in range(3):
            exx, eyy, gxy = rng.normal(size=3)
            Exy = np.array([[exx, gxy / 2], [gxy / 2, eyy]])
            E12 = R.T @ Exy @ R
            e_mat = np.array([E12[0, 0], E12[1, 1], 2 * E12[0, 1]])
            e_xy = np.array([exx, eyy, gxy])
            assert abs(e_xy @ Qb @ e_xy - e_mat @ Q @ e_mat) < 1e-12 * np.abs(Q).max()
    Q90 = Orthotropic(3.151e9, 0.4162e9, 0.4392e9, 0.31, 90.0).reduced_stiffness()
    assert abs(Q90[0, 0] - Q[1, 1]) < 1e-6 and abs(Q90[1, 1] - Q[0, 0]) < 1e-6


@pytest.mark.parametrize("angle", [0.0, 90.0])
def test_simply_supported_orthotropic_navier(angle):
    """SS orthotropic rectangle a x b: omega_mn = pi^2 sqrt((D11 (m/a)^4 + 2 (D12 + 2 D66)
    (m/a)^2 (n/b)^2 + D22 (n/b)^4) / (rho t)) (Navier, exact); first six within 0.5 %."""
    a, b, t, rho = 1.0, 0.7, 0.01, 381.98
    mat = Orthotropic(3.151e9, 0.4162e9, 0.4392e9, 0.31, angle)
    D = bending_stiffness(mat, t)
    m, n = np.meshgrid(np.arange(1, 8), np.arange(1, 8))
    p, q = m / a, n / b
    exact = np.sort((np.pi**2 * np.sqrt((D[0, 0] * p**4 + 2 * (D[0, 1] + 2 * D[2, 2]) * p**2 * q**2
                                         + D[1, 1] * q**4) / (rho * t))).ravel())[:6]
    panel = PlatePanel(a, a, b, 0.0, t, mat, rho)
    om, _ = PlateFE(panel, 10, 10, edges=dict(root="simple", tip="simple", leading="simple",
                                               trailing="simple")).solve(6)
    print(f"\nSS orthotropic, fibres at {angle} deg: errors vs Navier",
          np.array2string(om / exact - 1, precision=2))
    assert np.abs(om / exact - 1).max() < 0.005


# ---------------------------------------------------------------- (d) varying thickness
@pytest.mark.parametrize("form", ["root_tip", "callable"])
def test_tapered_thickness_strip_vs_beam(form):
    """Thickness tapering linearly 2 mm -> 1 mm along the span, nu = 0: the strip is the beam
    EI(y) = E b t(y)^3/12, m(y) = rho b t(y); first three bending frequencies within 1e-4 of
    an independent 1-D FE (100 elements)."""
    b, L, E, rho, t0, t1 = 0.1, 1.0, 70e9, 2700.0, 0.002, 0.001
    thick = (t0, t1) if form == "root_tip" else (lambda x, y: t0 + (t1 - t0) * y / L + 0 * x)
    om, _ = PlateFE(strip(b, t=thick), 2, 40).solve(3)
    ty = lambda y: t0 + (t1 - t0) * y / L  # noqa: E731
    ref = beam_fe(L, 100, lambda y: E * b * ty(y)**3 / 12, lambda y: 0 * y,
                  lambda y: rho * b * ty(y), n_modes=3)
    print(f"\ntapered-thickness strip ({form}): plate {np.round(om, 4)}, beam {np.round(ref, 4)}")
    assert np.abs(om / ref - 1).max() < 1e-4


def test_store_mass_off_node_vs_beam():
    """Point mass with rotary inertia at mid-span, between plate nodes (61 span elements), on
    the nu = 0 strip, against the beam with the same mass and inertia at a node of a 1-D FE.

    Beam shapes w = f(y) are plate shapes with the same Rayleigh quotient, so (min-max) the
    plate frequencies are at most the beam's; they are lower only by the plate's local
    flexibility under a concentrated mass (Kirchhoff point load, w ~ r^2 ln r), which
    matters little in the first two modes (asserted 1e-4) and more in the third (< 0.5 %).
    """
    b, L, t, E, rho = 0.1, 1.0, 0.002, 70e9, 2700.0
    m_plate = rho * b * t * L
    store = PointMass(0.5 * b, 0.5 * L, 0.4 * m_plate, roll_inertia=0.4 * m_plate * 0.05**2)
    om, _ = PlateFE(strip(b, point_masses=(store,)), 2, 61).solve(3)
    ref = beam_fe(L, 100, lambda y: E * b * t**3 / 12 + 0 * y, lambda y: 0 * y,
                  lambda y: rho * b * t + 0 * y, point=(50, store.mass, store.roll_inertia),
                  n_modes=3)
    clean = BETA1**2 * np.sqrt(E * t**2 / (12 * rho)) / L**2
    print(f"\nstrip with mid-span store: plate {np.round(om, 4)}, beam {np.round(ref, 4)}, "
          f"error {np.array2string(om / ref - 1, precision=2)}")
    assert om[0] < clean
    assert np.all(om < ref * (1 + 1e-6))
    assert np.abs(om[:2] / ref[:2] - 1).max() < 1e-4
    assert abs(om[2] / ref[2] - 1) < 5e-3


def test_point_mass_rigid_body_inertia_exact():
    """Stores off the nodes of a swept, tapered panel: for every rigid motion
    w = a + b x + c y (in the FE space) the stores' kinetic-energy form is exactly
    sum m (a + b x_p + c y_p)^2 + I_pitch b^2 + I_roll c^2."""
    stores = (PointMass(0.52, 0.47, 0.31, pitch_inertia=0.011, roll_inertia=0.004),
              PointMass(0.95, 0.83, 0.12, pitch_inertia=0.002))
    bare = agard_like_panel()
    fe0 = PlateFE(bare, 3, 5)
    fe = PlateFE(PlatePanel(**{**{f: getattr(bare, f) for f in bare.__dataclass_fields__},
                               "point_masses": stores}), 3, 5)
    Mp = fe.M - fe0.M
    for a, b_, c in ((1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0), (0.3, -1.2, 0.7)):
        u = _poly_dofs(fe, [a, b_, c, 0, 0, 0])
        exact = sum(p.mass * (a + b_ * p.x + c * p.y)**2 + p.pitch_inertia * b_**2
                    + p.roll_inertia * c**2 for p in stores)
        assert abs(u @ Mp @ u / exact - 1) < 1e-12


# ---------------------------------------------------------------- (e) swept / tapered mapping
def _corners_derivatives(P, xi, eta):
    """Map derivatives of the bilinear corner map, written out here independently."""
    x_xi = (1 - eta)[:, None] * (P[1] - P[0]) + eta[:, None] * (P[3] - P[2])
    x_eta = (1 - xi)[:, None] * (P[2] - P[0]) + xi[:, None] * (P[3] - P[1])
    return x_xi, x_eta, P[0] - P[1] - P[2] + P[3]


def _poly_dofs(fe, c):
    """Nodal DOFs (w, w_xi, w_eta, w_xi_eta) of w = c0 + c1 x + c2 y + c3 x^2 + c4 x y + c5 y^2."""
    P = fe.panel.corners()
    x, y = fe.nodes[:, 0], fe.nodes[:, 1]
    w = c[0] + c[1] * x + c[2] * y + c[3] * x**2 + c[4] * x * y + c[5] * y**2
    g = np.stack([c[1] + 2 * c[3] * x + c[4] * y, c[2] + c[4] * x + 2 * c[5] * y], -1)
    H = np.array([[2 * c[3], c[4]], [c[4], 2 * c[5]]])
    a, e, d = _corners_derivatives(P, fe.node_xi, fe.node_eta)
    w_a = np.einsum("ni,ni->n", a, g)
    w_e = np.einsum("ni,ni->n", e, g)
    w_ae = np.einsum("ni,ij,nj->n", a, H, e) + g @ d
    return np.stack([w, w_a, w_e, w_ae], -1).ravel()


def _polygon_moments(P):
    """Area and int x^2 dA of the polygon root LE, root TE, tip TE, tip LE (Green's theorem)."""
    poly = P[[0, 1, 3, 2]]
    xs, ys = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(xs, -1), np.roll(ys, -1)
    cr = xs * yn - xn * ys
    return 0.5 * cr.sum(), (cr * (xs**2 + xs * xn + xn**2)).sum() / 12.0


def agard_like_panel(thickness=0.01, material=None, side="right"):
    mat = material or Orthotropic(3.151e9, 0.4162e9, 0.4392e9, 0.31, 45.0)
    return PlatePanel(0.5587, 0.3682, 0.762, 46.72, thickness, mat, 381.98, root_x_le=0.1,
                      root_y=0.2, side=side)


@pytest.mark.parametrize("side", ["right", "left"])
def test_patch_test_swept_tapered(side):
    """On a swept, tapered (bilinear-map) panel the FE space holds every quadratic in (x, y):
    rigid motions have zero strain energy, constant curvatures the exact energy
    kappa^T D kappa * area, and the mass matrix integrates rho t and rho t x^2 exactly."""
    fe = PlateFE(agard_like_panel(side=side), 3, 4)
    t, rho = 0.01, 381.98
    D = bending_stiffness(fe.panel.material, t)
    area, ixx = _polygon_moments(fe.panel.corners())
    area, ixx = abs(area), abs(ixx)
    rng = np.random.default_rng(7)
    c = rng.normal(size=6)
    rigid = _poly_dofs(fe, np.r_[c[:3], 0, 0, 0])
    assert np.abs(fe.K @ rigid).max() < 1e-10 * abs(fe.K).max() * np.abs(rigid).max()
    u = _poly_dofs(fe, c)
    kappa = np.array([2 * c[3], 2 * c[5], 2 * c[4]])          # (w_xx, w_yy, 2 w_xy)
    assert abs(u @ fe.K @ u / (kappa @ D @ kappa * area) - 1) < 1e-11
    one = _poly_dofs(fe, [1, 0, 0, 0, 0, 0])
    xx = _poly_dofs(fe, [0, 1, 0, 0, 0, 0])
    assert abs(one @ fe.M @ one / (rho * t * area) - 1) < 1e-12
    assert abs(xx @ fe.M @ xx / (rho * t * ixx) - 1) < 1e-12


class _RotatedPanel(PlatePanel):
    """A panel whose corners are turned by ``rot`` (deg) about the origin (test only)."""
    rot = 30.0

    def corners(self):
        a = np.radians(self.rot)
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        return super().corners() @ R.T


def test_rotation_invariance_of_the_mapped_element():
    """Turning a swept tapered orthotropic panel and its fibres by 30 deg in its plane changes
    nothing physical: the frequencies must agree to 1e-9 (exercises the full Jacobian,
    y_xi != 0, and the off-axis D16, D26)."""
    p = agard_like_panel()
    q = _RotatedPanel(**{**{f: getattr(p, f) for f in p.__dataclass_fields__},
                         "material": Orthotropic(3.151e9, 0.4162e9, 0.4392e9, 0.31, 45.0 + 30.0)})
    a, _ = PlateFE(p, 6, 6).solve(6)
    b, _ = PlateFE(q, 6, 6).solve(6)
    assert np.abs(b / a - 1).max() < 1e-9


def test_swept_tapered_panel_convergence():
    """Nested meshes on the AGARD-like swept tapered planform (isotropic): the spaces are nested
    and the element conforming, so every frequency decreases monotonically, and the changes
    shrink by more than 2x per halving (observed order ~2; the corners limit it)."""
    p = agard_like_panel(material=Isotropic(70e9, 0.3))
    rows = np.array([PlateFE(p, n, n).solve(4)[0] for n in (2, 4, 8, 16)])
    d = -np.diff(rows, axis=0)
    print("\nswept tapered panel, omega (rad/s) for meshes 2, 4, 8, 16:\n",
          np.array2string(rows, precision=3))
    assert np.all(d > 0)
    assert np.all(d[1:] < 0.5 * d[:-1])


def test_swept_strip_approaches_swept_beam():
    """A slender swept strip clamped on a streamwise root tends to the beam along its swept axis,
    omega = 1.8751^2 sqrt(E t^2/(12 rho)) cos^2(sweep)/L^2; the root triangle stiffens it by
    O(c/L): the excess is below 1.5 % at c/L = 1/20 and about halves at c/L = 1/40."""
    L, t, E, rho, sweep = 1.0, 0.002, 70e9, 2700.0, 30.0
    ref = BETA1**2 * np.sqrt(E * t**2 / (12 * rho)) * (np.cos(np.radians(sweep)) / L)**2
    ex = []
    for c in (0.05, 0.025):
        om, _ = PlateFE(PlatePanel(c, c, L, sweep, t, Isotropic(E, 0.0), rho), 2, 60).solve(1)
        ex.append(om[0] / ref - 1)
    print(f"\nswept strip (30 deg) excess over swept-beam theory: c/L=1/20 {100 * ex[0]:.3f} %, "
          f"c/L=1/40 {100 * ex[1]:.3f} %")
    assert 0 < ex[1] < ex[0] < 0.015
    assert 1.5 < ex[0] / ex[1] < 2.5


def test_nodal_slopes_match_the_interpolated_field():
    """The ModalModel slopes (from w_xi, w_eta through the inverse Jacobian) equal central
    differences of the FE field evaluated with the shape functions, on a swept tapered panel."""
    fe = PlateFE(agard_like_panel(), 4, 4)
    mm = fe.modal_model(3)
    assert isinstance(mm, ModalModel)
    assert np.all(np.abs(mm.shapes).max(axis=1) == 1.0)
    assert np.allclose(mm.generalized_masses,
                       np.einsum("ij,ij->j", fe.vectors, fe.M @ fe.vectors), rtol=1e-14)
    interior = np.flatnonzero((fe.node_xi > 0) & (fe.node_xi < 1) & (fe.node_eta > 0)
                              & (fe.node_eta < 1))
    h = 1e-6
    for k in interior[:5]:
        x, y = fe.nodes[k]
        w_at = lambda px, py: fe.interpolate(fe.vectors, px, py)[0]  # noqa: E731
        wx = (w_at(x + h, y) - w_at(x - h, y)) / (2 * h)
        wy = (w_at(x, y + h) - w_at(x, y - h)) / (2 * h)
        scale = np.abs(mm.slopes).max()
        assert np.abs(wx[:, 0] - mm.slopes[:, k, 0]).max() < 1e-6 * scale
        assert np.abs(wy[:, 0] - mm.slopes[:, k, 1]).max() < 1e-6 * scale


# ---------------------------------------------------------------- (f) AGARD 445.6
AGARD_README = np.array([60.3135, 239.7976, 303.7804, 575.1925])   # rad/s, data/agard445/README.md


def agard_445_6(fibre="quarter-chord"):
    """The AGARD 445.6 weakened panel as a plate: NACA 65A004 thickness, laminated mahogany."""
    from aerowarp.geometry.sections import Section
    cr, ct, s, sweep = 0.5587, 0.3682, 0.762, 46.72
    tan_le = np.tan(np.radians(sweep))
    sec = Section("naca65a", 0.04)

    def thickness(x, y):
        c = cr + (ct - cr) * y / s
        return 2.0 * sec.half_thickness((x - y * tan_le) / c) * c

    frac = 0.25 if fibre == "quarter-chord" else 0.5
    lam = np.degrees(np.arctan((s * tan_le + frac * (ct - cr)) / s))
    mat = Orthotropic(3.151e9, 0.4162e9, 0.4392e9, 0.31, 90.0 - lam)
    return PlatePanel(cr, ct, s, sweep, thickness, mat, 381.98)


def test_agard_445_6_frequencies_reported():
    """Reported, not matched (the original FE model is not public): the first four frequencies
    against the README's. Asserted: mode 1 is first bending (one-signed deflection), mode 2
    first torsion (tip leading and trailing edges move in opposite directions), and the plate
    mass equals rho * int t dA computed from the section area."""
    from aerowarp.geometry.sections import Section
    p = agard_445_6()
    fe = PlateFE(p, 12, 12)
    mm = fe.modal_model(4)
    print("\nAGARD 445.6 (plate, 65A004 thickness, fibres along c/4):")
    for k in range(4):
        err = 100 * (mm.frequencies[k] / AGARD_README[k] - 1)
        print(f"  mode {k + 1}: {mm.frequencies[k]:9.3f} rad/s ({mm.frequencies_hz[k]:7.3f} Hz)"
              f"   README {AGARD_README[k]:9.4f}   {err:+6.2f} %")
    w = mm.shapes
    assert np.all(w[0] >= -1e-12)
    tip = np.flatnonzero(fe.node_eta == 1.0)
    le, te = w[1, tip[0]], w[1, tip[-1]]
    assert le * te < 0
    xs = np.linspace(0, 1, 20001)
    sec = Section("naca65a", 0.04)
    area_ratio = trapezoid(2 * sec.half_thickness(xs), xs)       # section area / c^2
    cr, ct, s = 0.5587, 0.3682, 0.762
    int_c2 = s * (cr**2 + cr * ct + ct**2) / 3
    volume = area_ratio * int_c2
    print(f"  plate mass {fe.plate_mass:.4f} kg (rho * volume {381.98 * volume:.4f} kg)")
    assert abs(fe.plate_mass / (381.98 * volume) - 1) < 2e-3

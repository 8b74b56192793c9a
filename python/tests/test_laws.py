"""The laws, the NTD and the calibration from Python: shapes, dtypes and the C++ results."""

import numpy as np
import pytest

import grindforce as g


def test_run_equals_a_loop_over_step_bit_for_bit():
    p = g.ImpedanceParams(law=g.ImpedanceLaw.dpavic, m=1.0, b=5.0, k=0.0, sigma=0.003)
    rng = np.random.default_rng(7)
    f_d = np.where(np.arange(3000) < 1000, 5.0, 10.0)
    f_m = rng.normal(4.0, 0.5, 3000)
    a = g.ImpedanceController(p)
    out = a.run(f_d, f_m)
    b = g.ImpedanceController(p)
    dx, gamma, status = [], [], []
    for fd, fm in zip(f_d, f_m):
        status.append(int(b.step(fd, fm)))
        dx.append(b.command_offset)
        gamma.append(b.state.gamma)
    assert out["dx"].dtype == np.float64 and out["dx"].shape == (3000,)
    assert out["status"].dtype == np.uint8
    assert np.array_equal(out["dx"].view(np.uint64), np.array(dx).view(np.uint64))
    assert np.array_equal(out["gamma"], gamma) and list(out["status"]) == status
    assert a.state.samples == b.state.samples == 3000
    assert set(out) == {"dx", "dx_rate", "gamma", "f_reference", "error", "delta_b", "status"}


def test_the_ntd_reaches_the_step_without_overshoot():
    ntd = g.TrackingDifferentiator(r=100.0, h=0.01, ts=0.001)
    x1, x2, status = ntd.run(np.full(2000, 10.0))
    assert x1.shape == x2.shape == status.shape == (2000,)
    assert x1.max() <= 10.0 + 1e-9 and abs(x1[-1] - 10.0) < 1e-6
    assert ntd.reference == x1[-1]
    # the same as the per-sample update
    other = g.TrackingDifferentiator(r=100.0, h=0.01, ts=0.001)
    for _ in range(2000):
        other.update(10.0)
    assert other.reference == x1[-1]


def test_calibration_recovers_the_tool_from_noiseless_poses():
    truth = g.GravityParams.paper()
    q = g.suggest_poses(12, 60.0)
    assert q.shape == (12, 4) and q.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    poses = g.synthesize_poses(truth, q, force_noise=0.0, torque_noise=0.0)
    assert poses.shape == (12, 10)
    cal = g.calibrate(poses)
    assert cal.poses == 12 and cal.force_residual.shape == (12,)
    assert cal.params.weight == pytest.approx(truth.weight, rel=1e-9)
    np.testing.assert_allclose(cal.params.com, truth.com, atol=1e-9)
    np.testing.assert_allclose(cal.params.force_bias, truth.force_bias, atol=1e-9)
    # the compensator removes the weight at each pose
    comp = g.GravityCompensator(cal.params)
    status, contact = comp.compensate(poses[5, 4:], poses[5, :4])
    assert status == g.Status.ok and contact.shape == (6,)
    np.testing.assert_allclose(contact, 0.0, atol=1e-9)
    np.testing.assert_allclose(g.gravity_wrench(truth, poses[5, :4]), poses[5, 4:], atol=1e-12)


def test_the_exact_verdict_and_routh_from_params():
    p = g.ImpedanceParams()
    v = g.analyze_stability(p, g.LoopPlant(stiffness=2000.0))
    assert v.poles.shape == (v.states,) and np.max(np.abs(v.poles)) == v.spectral_radius
    r = g.paper_routh_verdict(p, 2000.0)
    assert r.degree == 4 and r.coefficients.shape == (5,)
    assert r.coefficients[0] == pytest.approx(p.ts * p.m)


def test_every_public_function_has_a_docstring_with_units():
    names = [n for n in dir(g) if not n.startswith("_")]
    for n in names:
        obj = getattr(g, n)
        if callable(obj):
            assert obj.__doc__ and obj.__doc__.strip(), n
    assert "[N/m]" in g.stability.__doc__ and "[N]" in g.ImpedanceController.step.__doc__


def test_every_law_has_its_factory_admittance_too():
    # the admittance baseline had no factory: its feed-forward part is the displacement c_ff * f_r a
    # spring of compliance c_ff needs, c_ff * 5 N once the NTD has reached the reference; a
    # negative compliance is refused where the law is configured
    p = g.ImpedanceParams.admittance(m=1.0, b=50.0, k=0.0, compliance=0.002, r=100.0, h=0.01)
    assert p.law == g.ImpedanceLaw.admittance
    assert p.feedforward_compliance == 0.002 and p.r == 100.0 and p.h == 0.01
    c = g.ImpedanceController(p)
    out = c.run(np.full(3000, 5.0), np.full(3000, 5.0))
    assert abs(out["f_reference"][-1] - 5.0) < 1e-9
    assert abs(c.state.feedforward - 0.002 * 5.0) < 1e-12
    with pytest.raises(ValueError, match="feedforward_compliance"):
        g.ImpedanceController(g.ImpedanceParams.admittance(m=1.0, b=50.0, k=0.0, compliance=-1.0, r=100.0, h=0.01))

"""Tests of the notebook 07 checkers: right answers pass, typical mistakes get feedback."""

import numpy as np

from lexsdp_teach.clik import reference_acceleration
from lexsdp_teach.exercises import nb07_clik as ex
from lexsdp_teach.robots.planar import PlanarArm


def test_gains(capsys):
    assert ex.check_gains((9.0, 18.0))
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_gains((18.0, 9.0))
    assert "swapped" in capsys.readouterr().out
    assert not ex.check_gains((-9.0, 18.0))
    assert "sign" in capsys.readouterr().out
    assert not ex.check_gains(None)
    assert "no answer" in capsys.readouterr().out


def test_sigma_tilde(capsys):
    assert ex.check_sigma_tilde(reference_acceleration)
    assert "Correct" in capsys.readouterr().out

    def plus_drift(J, J_dot, qd, s, sd, sdd, sddd, K_D, K_P):
        return sddd + J_dot @ qd + K_D @ (sdd - J @ qd) + K_P @ (sd - s)

    assert not ex.check_sigma_tilde(plus_drift)
    assert "wrong sign" in capsys.readouterr().out

    def swapped(J, J_dot, qd, s, sd, sdd, sddd, K_D, K_P):
        return sddd - J_dot @ qd + K_P @ (sdd - J @ qd) + K_D @ (sd - s)

    assert not ex.check_sigma_tilde(swapped)
    assert "swapped" in capsys.readouterr().out

    def no_drift(J, J_dot, qd, s, sd, sdd, sddd, K_D, K_P):
        return sddd + K_D @ (sdd - J @ qd) + K_P @ (sd - s)

    assert not ex.check_sigma_tilde(no_drift)
    assert "missing" in capsys.readouterr().out
    assert not ex.check_sigma_tilde(lambda *a: None)
    assert "None" in capsys.readouterr().out


def test_dt_limit(capsys):
    assert ex.check_dt_limit(2.0 / 12.0)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_dt_limit(2.0 * 12.0 / 20.0)
    assert "det" in capsys.readouterr().out
    assert not ex.check_dt_limit(0.2)
    assert "first-order" in capsys.readouterr().out
    assert not ex.check_dt_limit(0.05)
    assert "stable" in capsys.readouterr().out


def test_jacobian_dot(capsys):
    arm = PlanarArm(ex.ARM_LENGTHS)
    ref = arm.planar_jacobian_dot(np.array(ex.ARM_Q), np.array(ex.ARM_QD))[:2]
    assert ex.check_jacobian_dot(ref)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_jacobian_dot(-ref)
    assert "sign" in capsys.readouterr().out
    assert not ex.check_jacobian_dot(ref.T)
    assert "transposed" in capsys.readouterr().out

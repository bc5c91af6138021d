"""The choice of the preoperative and postoperative humerus views (geometry.view_selection):
the fits are replaced by stand-ins whose IoU per view is known, so only the rule is tested."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import geometry_settings
from rtsa.geometry import shoulder
from rtsa.geometry.fitting import ScanResult
from rtsa.geometry.overlap import Fit, Pose

ANGLES = np.arange(72) * 5.0


class _Model:
    angles = ANGLES


def _result(view: int, iou: float) -> ScanResult:
    pose = Pose(1.0, 0.0, np.zeros(2), np.zeros(2))
    return ScanResult(view, float(ANGLES[view]), 10.0, Fit(pose, iou, True, 1), True, 1, [])


def _best(iou_per_view: np.ndarray, views) -> ScanResult:
    allowed = np.arange(72) if views is None else np.asarray(views)
    v = int(allowed[np.argmax(iou_per_view[allowed])])
    return _result(v, float(iou_per_view[v]))


def _peaks(*peaks) -> np.ndarray:
    """IoU per view: a background of 0.90 and Gaussian peaks (view angle [deg], height)."""
    d = lambda a: (ANGLES - a + 180.0) % 360.0 - 180.0  # noqa: E731
    return 0.90 + sum(h * np.exp(-0.5 * (d(a) / 10.0) ** 2) for a, h in peaks)


@pytest.fixture
def stand_ins(monkeypatch):
    """Preop IoU: best at 285 deg (0.985), second peak at 175 deg (0.984); postop IoU: best at
    170 deg (0.97), 0.91 near 285 deg."""
    pre = _peaks((285.0, 0.085), (175.0, 0.084))
    post = _peaks((170.0, 0.07), (290.0, 0.01))
    calls = {"preop": [], "postop": []}

    def fit_preop(preop, model, mags, s, views=None):
        calls["preop"].append(views)
        return _best(pre, views)

    def fit_postop(postop, model, pre_fit, m_post, s, post_hulls=None, window="preop"):
        if isinstance(window, str):
            window = shoulder._window(model, pre_fit.angle_deg, s)
        calls["postop"].append(window)
        return _best(post, window), post_hulls, None

    monkeypatch.setattr(shoulder, "fit_preop", fit_preop)
    monkeypatch.setattr(shoulder, "_fit_postop", fit_postop)
    monkeypatch.setattr(shoulder, "_postop_hulls", lambda model, s: ([], None))
    monkeypatch.setattr(shoulder, "_postop_magnifications", lambda pre_fit, cl, mags, s: [10.0])
    return calls


def _pair(s):  # the view choice of the fixed resection rules (the fitted cut: _fit_pair_with_cut)
    pre, post, _, _, _, pairs = shoulder._fit_humerus_pair(None, None, _Model(), np.array([10.0]), None, s)
    return pre.angle_deg, post.angle_deg, pairs


def test_thesis_selection_follows_the_preoperative_optimum(stand_ins):
    pre, post, pairs = _pair(geometry_settings(resection_rule="articular", view_selection="preop", postop_view_window_deg=30.0))
    assert (pre, post) == (285.0, 290.0)  # postop: the best within 30 deg of 285 (the 170 peak is out of reach)
    assert pairs is None


def test_joint_selection_takes_the_pair_with_the_larger_iou_sum(stand_ins):
    pre, post, pairs = _pair(geometry_settings(resection_rule="articular", view_selection="joint", postop_view_window_deg=30.0))
    assert pairs["kept"] == "joint"
    assert abs(pre - 175.0) <= 5.0 and post == 170.0
    assert pairs["joint"]["iou_sum"] > pairs["thesis"]["iou_sum"]
    assert abs((pre - post + 180) % 360 - 180) <= 30.0
    # the repeated preop fit searched only the window around the free postop view (170 deg)
    near = stand_ins["preop"][-1]
    assert near is not None and set(ANGLES[near]) == set(np.arange(140.0, 201.0, 5.0))


def test_joint_selection_keeps_the_thesis_pair_when_the_views_agree(stand_ins, monkeypatch):
    post = _peaks((280.0, 0.07))
    monkeypatch.setattr(shoulder, "_fit_postop", lambda postop, model, pre_fit, m_post, s, post_hulls=None,
                        window="preop": (_best(post, shoulder._window(model, pre_fit.angle_deg, s)
                                                if isinstance(window, str) else window), post_hulls, None))
    pre, post_view, pairs = _pair(geometry_settings(resection_rule="articular", view_selection="joint", postop_view_window_deg=30.0))
    assert (pre, post_view) == (285.0, 280.0)
    assert pairs is None
    assert len(stand_ins["preop"]) == 1  # no second preoperative fit


def test_unknown_view_selection_is_refused(stand_ins):
    with pytest.raises(ValueError, match="view_selection"):
        _pair(geometry_settings(resection_rule="articular", view_selection="both"))

"""The constant-then-linear learning-rate schedule: resumes follow their own config, and a
schedule that a run's length would never reach is reported."""

from __future__ import annotations

import pytest
import torch

from sketchpatch.models.schedule import LinearDecay, linear_decay_scheduler, schedule_warning


def _optimizer() -> torch.optim.Optimizer:
    return torch.optim.SGD([torch.nn.Parameter(torch.zeros(1))], lr=1.0)


def test_linear_decay_factor():
    decay = LinearDecay(4, 4)
    assert [decay(t) for t in (0, 3, 4, 6, 8, 20)] == [1.0, 1.0, 1.0, 0.5, 0.0, 0.0]
    assert LinearDecay(2, 0)(2) == 0.0


def test_a_resumed_schedule_follows_its_new_config():
    opt = _optimizer()
    first = linear_decay_scheduler(opt, 100, 100)  # a long constant phase, saved at t = 6
    for _ in range(6):
        opt.step()
        first.step()
    state = first.state_dict()
    opt2 = _optimizer()
    resumed = linear_decay_scheduler(opt2, 6, 4)  # extended with a decay from t = 6
    resumed.load_state_dict(state)
    assert resumed.last_epoch == 6
    opt2.step()
    resumed.step()
    assert opt2.param_groups[0]["lr"] == pytest.approx(0.75)  # 1 - (7 - 6) / 4


@pytest.mark.parametrize(
    ("schedule", "max_steps", "expected"),
    [
        ({"n_constant": 3000, "n_decay": 1000, "unit": "step"}, 4000, "never starts"),
        ({"n_constant": 1500, "n_decay": 1000, "unit": "step"}, 4000, "does not finish"),
        ({"n_constant": 1500, "n_decay": 500, "unit": "step"}, 4000, None),
        ({"n_constant": 3000, "n_decay": 1000, "unit": "epoch"}, 4000, None),
        ({"n_constant": 3000, "n_decay": 1000, "unit": "step"}, -1, None),
    ],
)
def test_schedule_warning(schedule, max_steps, expected):
    why = schedule_warning(schedule, max_steps)
    if expected is None:
        assert why is None
    else:
        assert expected in why and "2000 batches" in why and "n_constant=1500" in why


def test_a_generator_only_run_counts_one_update_per_batch():
    schedule = {"n_constant": 750, "n_decay": 250, "unit": "step"}
    assert schedule_warning(schedule, 1000, updates_per_batch=1) is None
    assert "500 batches" in schedule_warning(schedule, 1000)

"""The constant-then-linear learning-rate schedule: resumes follow their own config, and a
schedule that a run's length would never reach is reported."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
import torch
from lightning.pytorch.callbacks import Timer

from sketchpatch.models.schedule import (
    LinearDecay,
    fit_to_time,
    linear_decay_scheduler,
    schedule_warning,
    set_schedule,
)
from sketchpatch.training.callbacks import ScheduleToTimeBudget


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


def test_fit_to_time_scales_both_phases_to_the_batches_that_fit():
    # 600 s left at 0.5 s a batch, 95 %: 1140 more batches after 60 -> 1200 of 2000 fit
    assert fit_to_time(1500, 500, 60, 600.0, 0.5) == (900, 300)
    assert fit_to_time(1500, 500, 60, 2000.0, 0.5) is None  # all 2000 fit
    assert fit_to_time(1500, 500, 0, 0.0, 0.5) == (0, 1)  # no time: decay at once
    assert fit_to_time(1500, 500, 10, 100.0, 0.0) is None  # no pace measured


def test_set_schedule_changes_the_decay_from_the_next_step():
    opt = _optimizer()
    scheduler = linear_decay_scheduler(opt, 100, 100)
    for _ in range(4):
        opt.step()
        scheduler.step()
    set_schedule(scheduler, 4, 4)
    opt.step()
    scheduler.step()
    assert scheduler.last_epoch == 5
    assert opt.param_groups[0]["lr"] == pytest.approx(0.75)  # 1 - (5 - 4) / 4
    assert scheduler.state_dict()["lr_lambdas"] == [None]  # not saved: resumes use the config


def _budget_run(monkeypatch) -> tuple:
    """An optimiser with a 1500 + 500 batch schedule, and a stand-in trainer (100 s left of
    its time budget) and module for :class:`ScheduleToTimeBudget`."""
    opt = _optimizer()
    scheduler = linear_decay_scheduler(opt, 1500, 500)
    timer = Timer(duration={"seconds": 100})
    monkeypatch.setattr(timer, "time_remaining", lambda stage="train": 100.0)
    trainer = SimpleNamespace(
        callbacks=[timer],
        lr_scheduler_configs=[SimpleNamespace(scheduler=scheduler)],
        strategy=SimpleNamespace(broadcast=lambda obj, src=0: obj),
    )
    module = SimpleNamespace(hparams={"schedule": {"n_constant": 1500, "n_decay": 500,
                                                   "unit": "step"}})  # fmt: skip
    return opt, scheduler, trainer, module


def test_schedule_to_time_budget_fits_the_schedulers_of_a_run(monkeypatch):
    opt, scheduler, trainer, module = _budget_run(monkeypatch)
    clock = iter(float(t) for t in range(0, 200, 2))  # read at batches 2 and 4: 1 s a batch
    monkeypatch.setattr("sketchpatch.training.callbacks.time.perf_counter", lambda: next(clock))
    callback = ScheduleToTimeBudget(probe=4, warmup=2)
    for _ in range(4):
        opt.step()
        scheduler.step()
        callback.on_train_batch_end(trainer, module)
    # 100 s left at 1 s a batch, 95 %: 95 more after the 4 done -> 99 of 2000 batches fit
    assert callback.fitted == (74, 25)
    for _ in range(74 - 4):
        scheduler.step()
    scheduler.step()
    assert opt.param_groups[0]["lr"] == pytest.approx(1 - 1 / 25)
    # an epoch schedule, or no time limit: untouched
    module.hparams["schedule"]["unit"] = "epoch"
    untouched = ScheduleToTimeBudget(probe=4, warmup=2)
    for _ in range(4):
        untouched.on_train_batch_end(trainer, module)
    assert untouched.fitted is None


def test_schedule_to_time_budget_refits_while_the_rate_is_constant(monkeypatch):
    opt, scheduler, trainer, module = _budget_run(monkeypatch)
    # read at batch 2 (warm-up over), 4 (2 s a batch), 14 (1 s a batch), 24
    clock = iter([0.0, 4.0, 14.0, 24.0])
    monkeypatch.setattr("sketchpatch.training.callbacks.time.perf_counter", lambda: next(clock))
    callback = ScheduleToTimeBudget(probe=4, warmup=2, refit=10)

    def batch() -> None:
        opt.step()
        scheduler.step()
        callback.on_train_batch_end(trainer, module)

    for _ in range(4):
        batch()
    assert callback.fitted == (38, 13)  # 4 + 47 batches fit at 2 s a batch
    for _ in range(10):
        batch()
    assert callback.fitted == (81, 28)  # the faster pace: 14 + 95 fit
    for _ in range(70):  # into the decay (batch 84 > 81) before the next look
        scheduler.step()
    for _ in range(10):
        batch()
    assert callback.fitted == (81, 28)  # the decay has begun: left as it was
    with pytest.raises(ValueError, match="refit"):
        ScheduleToTimeBudget(refit=0)

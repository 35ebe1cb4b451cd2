"""Parallel episode collection (pnd.learn.parallel): reproducible from the seed, resumable bit for bit,
equal to a brute-force serial reimplementation of the lag-N schedule, and safe when a worker fails."""
import csv
import os
import signal

import numpy as np
import pytest
import torch

from pnd.learn import CheckpointError, DQNAgent, DQNConfig
from pnd.learn.checkpoint import load_checkpoint, read_fingerprint
from pnd.learn.trainer import DQNTrainer, TrainingError, TrainingInterrupted, TrainOptions
from pnd.learn.workers import EXPLORE

from ._toytask import ToyTask

CFG = DQNConfig(epsilon_episodes=6, learning_starts=8, batch_size=8, target_update=5)
E = 7


def _trainer(out, episodes, workers=2, task=None, **kw):
    opt = TrainOptions(episodes=episodes, seed=0, out=str(out), progress=False, workers=workers,
                       **{"checkpoint_every": 2, **kw})
    return DQNTrainer(task if task is not None else ToyTask(), opt, CFG)


def _rows(out):
    with open(os.path.join(out, "episodes.csv")) as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def _same_agent(a, b):
    for x, y in zip(a.q_net.state_dict().values(), b.q_net.state_dict().values()):
        assert torch.equal(x, y)
    for x, y in zip(a.target_net.state_dict().values(), b.target_net.state_dict().values()):
        assert torch.equal(x, y)
    ra, rb = a.replay.state_dict(), b.replay.state_dict()
    assert ra.keys() == rb.keys()
    for k in ra:
        va, vb = ra[k], rb[k]
        assert (torch.equal(va, vb) if isinstance(va, torch.Tensor) else np.array_equal(va, vb)), k
    assert a.grad_steps == b.grad_steps and a.env_steps == b.env_steps
    assert a.rng.bit_generator.state == b.rng.bit_generator.state


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    out = tmp_path_factory.mktemp("par")
    tr = _trainer(out, E)
    tr.train()
    return out, tr


def test_same_seed_same_run(straight, tmp_path):
    out, tr = straight
    again = _trainer(tmp_path, E)
    again.train()
    assert _rows(tmp_path) == _rows(out) and len(_rows(out)) == E
    _same_agent(again.agent, tr.agent)
    assert read_fingerprint(os.path.join(out, "checkpoint.pt"))["workers"] == 2


def test_resume_is_bit_for_bit(straight, tmp_path):
    out, tr = straight
    _trainer(tmp_path, 3).train()  # stops with episodes 3 .. 4 still to be collected
    st = load_checkpoint(os.path.join(tmp_path, "checkpoint.pt"))
    assert [w["learnt"] for w in st["parallel"]["weights"]] == [2, 3]  # what episodes 3 and 4 run with
    b = _trainer(tmp_path, E)
    b.train(resume=True)
    assert _rows(tmp_path) == _rows(out)
    _same_agent(b.agent, tr.agent)


def _reference(episodes, workers, seed=0):
    """The lag-N schedule run serially in one process, written out from its description."""
    learner, actor = ToyTask(), ToyTask()
    torch.manual_seed(seed)
    agent = DQNAgent(learner.network, learner.n_actions, CFG.replace(seed=seed), obs_dim=learner.obs_dim)
    weights = [{k: v.clone() for k, v in agent.q_net.state_dict().items()}]  # weights[m]: after m episodes
    actions = []
    for k in range(episodes):
        actor.network.load_state_dict(weights[max(0, k - workers + 1)])
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(EXPLORE, k)))
        eps = agent.schedule.value(k)

        def policy(obs, q):
            return int(rng.integers(actor.n_actions)) if rng.random() < eps else int(np.argmax(q))

        seen = []
        rec, _ = actor.episode(policy, actor.rest, lambda o, a, r, n: seen.append((o, a, r, n)))
        for o, a, r, n in seen:
            agent.observe(o, a, r, n, False)
        agent.end_episode()
        weights.append({k2: v.clone() for k2, v in agent.q_net.state_dict().items()})
        actions.append(rec["actions"])
    return agent, actions


@pytest.mark.parametrize("workers", [2, 3])
def test_equals_serial_reference(straight, tmp_path, workers):
    if workers == 2:
        out, tr = straight
    else:
        out, tr = tmp_path, _trainer(tmp_path, E, workers=3)
        tr.train()
    agent, actions = _reference(E, workers)
    assert [r["actions"] for r in _rows(out)] == actions
    _same_agent(tr.agent, agent)


def test_differs_from_in_process(straight, tmp_path):
    # the lag is real: the same seed in one process gives another run (its own checkpoint, no 'workers' key)
    out, tr = straight
    one = _trainer(tmp_path, E, workers=1)
    one.train()
    assert "workers" not in read_fingerprint(os.path.join(tmp_path, "checkpoint.pt"))
    assert [r["actions"] for r in _rows(tmp_path)] != [r["actions"] for r in _rows(out)]


def test_other_worker_count_is_refused(straight, tmp_path):
    _trainer(tmp_path, 2).train()
    with pytest.raises(CheckpointError, match=r"workers = 2, this run has workers = 1.*--workers 2"):
        _trainer(tmp_path, 4, workers=1).train(resume=True)
    with pytest.raises(CheckpointError, match=r"workers = 2, this run has workers = 3"):
        _trainer(tmp_path, 4, workers=3).train(resume=True)


def test_worker_crash_keeps_what_was_written(tmp_path):
    tr = _trainer(tmp_path, 6, task=ToyTask(crash_after=1), checkpoint_every=5)
    # worker 0 runs episodes 0, 2, 4: it dies at its second, episode 2
    with pytest.raises(TrainingError, match=r"episode 2: worker 0 \(pid \d+\) died while running episode 2 "
                                            r"\(exit code 3\).*holds the 2 finished episodes"):
        tr.train()
    assert len(_rows(tmp_path)) == 2
    st = load_checkpoint(os.path.join(tmp_path, "checkpoint.pt"))
    assert st["episode"] == 2 and [w["learnt"] for w in st["parallel"]["weights"]] == [1, 2]
    # and the run goes on from there, as if nothing had happened
    b = _trainer(tmp_path, E)
    b.train(resume=True)
    ref, actions = _reference(E, 2)
    assert [r["actions"] for r in _rows(tmp_path)] == actions
    _same_agent(b.agent, ref)


def test_worker_error_names_the_episode(tmp_path):
    with pytest.raises(TrainingError, match=r"^episode 2: toy physics blew up;"):
        _trainer(tmp_path, 4, task=ToyTask(fail_after=1)).train()
    assert len(_rows(tmp_path)) == 2


def test_worker_that_cannot_build_is_reported(tmp_path):
    with pytest.raises(TrainingError, match=r"^workers = 2: worker 0 could not build its task: ValueError: toy scene"):
        _trainer(tmp_path, 3, task=ToyTask(fail_build=True)).train()


def test_sigint_keeps_the_last_learnt_episode(straight, tmp_path):
    out, tr = straight
    a = _trainer(tmp_path, E)
    learn = a._learn

    def learn_then_interrupt(*t):  # SIGINT in the learner while it learns episode 4 (5 .. in flight)
        m = learn(*t)
        if a.agent.env_steps == 4 * 10 + 3:
            os.kill(os.getpid(), signal.SIGINT)
        return m

    a._learn = learn_then_interrupt
    with pytest.raises(TrainingInterrupted, match="holds the 4 finished episodes"):
        a.train()
    b = _trainer(tmp_path, E)
    b.train(resume=True)
    assert _rows(tmp_path) == _rows(out)
    _same_agent(b.agent, tr.agent)


def test_collection_overlaps(tmp_path):
    # the toy's "physics" sleeps 0.05 s per action: CPU load cannot make it faster, only overlap can
    tr = _trainer(tmp_path, 10, task=ToyTask(step_s=0.05), checkpoint_every=50)
    tr.train()
    steady = [r["wall_s"] for r in tr.rows[2:]]
    assert sum(steady) < 0.8 * len(steady) * 10 * 0.05  # serial: 0.5 s per episode; two workers: about half


def test_continue_tasks_and_tasks_without_recipe_are_refused(tmp_path):
    with pytest.raises(TrainingError, match="reset='continue'.*cannot be collected ahead"):
        _trainer(tmp_path / "c", 2, task=ToyTask(continues=True))
    t = ToyTask()
    t.recipe = None
    with pytest.raises(TrainingError, match="no recipe"):
        _trainer(tmp_path / "r", 2, task=t)
    with pytest.raises(TrainingError, match="workers must be a positive integer"):
        _trainer(tmp_path / "w", 2, workers=0)
    assert not os.path.exists(tmp_path / "c") and not os.path.exists(tmp_path / "r")

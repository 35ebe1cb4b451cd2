"""Learning shown, not claimed: a fixed-seed DQN run on the tiny tube ends with a pumping greedy policy.

150 episodes of 10 actions (5 s simulated each; the whole test ran 5.4 min alone and 6.2 min beside a
second test worker on the 2-core machine, 2026-12-22: the suite's longest, so tests/conftest.py starts it
first).  The greedy policy's dimensionless reward must reach 0.8 x the hand-written travelling wave's (best
hold) and stay clearly above random contractions, with no fluid leaking out.
"""
import pytest

from pnd.learn import DQNConfig
from pnd.scenes.peristalsis.evaluation import evaluate_scene
from pnd.scenes.peristalsis.training import Trainer, TrainOptions

EPISODES = 150
CONFIG = DQNConfig(epsilon_episodes=100, replay_capacity=50_000)


@pytest.mark.slow
def test_tiny_learns_peristalsis(tmp_path):
    tr = Trainer(TrainOptions(preset="tiny", episodes=EPISODES, seed=0, out=str(tmp_path), checkpoint_every=50,
                              progress=False, symmetry=True), CONFIG)
    summary = tr.train()
    res = evaluate_scene(tr.scene, seeds=2, holds=(1, 2))
    g, r, w = (res[k]["dimensionless_reward_mean"] for k in ("greedy", "random", "wave"))
    print(f"greedy {g:.3f} random {r:.3f} wave {w:.3f} (hold {res['wave']['hold']}); {summary['s_per_episode']:.2f} s/episode")
    assert w > 0.3
    assert g >= 0.8 * w
    assert g > r + 0.3
    assert res["greedy"]["wave_speed_cm_s"] > 0
    assert summary["leaked_max"] == 0
    assert max(res[k]["leaked_particles"] for k in ("greedy", "random", "wave")) == 0

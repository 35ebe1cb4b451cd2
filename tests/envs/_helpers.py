"""Shared helpers of the env tests: short tiny episodes and transition comparison."""

FAST = {"settle": 0.1, "actions": 3}
"""Short tiny episodes: 0.1 s of settling at build, 3 actions of 0.5 s (500 ticks) each."""


def serial_transitions(seeds, actions, noise, **kw):
    """Reference: one PeristalsisEnv per seed stepped serially with same-step autoreset, as the vector envs do."""
    import numpy as np

    from pnd.envs import PeristalsisEnv

    out = []
    for i, s in enumerate(seeds):
        env = PeristalsisEnv("tiny", noise=noise, **dict(FAST, **kw))
        obs, _ = env.reset(seed=s)
        rows = [obs]
        for a in actions[:, i]:
            o, r, te, tr, info = env.step(int(a))
            if te or tr:  # same-step autoreset: the row then carries the reset's observation and info
                rows.append(("final", o, info["dx"]))
                o, info = env.reset()
            rows.append((o, r, te, tr, info["dx"], info["displacement"]))
        out.append(rows)
        env.close()
    return out


def vector_transitions(envs, seed, actions):
    import numpy as np

    obs, _ = envs.reset(seed=seed)
    out = [[o] for o in obs]
    for a in actions:
        o, r, te, tr, info = envs.step(a)
        for i in range(envs.num_envs):
            if te[i] or tr[i]:
                out[i].append(("final", info["final_obs"][i], info["final_info"]["dx"][i]))
            out[i].append((o[i], r[i], te[i], tr[i], info["dx"][i], info["displacement"][i]))
    return out


def assert_same(a, b):
    import numpy as np

    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert len(ra) == len(rb)
        for x, y in zip(ra, rb):
            if isinstance(x, tuple):
                assert len(x) == len(y)
                for u, v in zip(x, y):
                    if isinstance(u, str):
                        assert u == v
                    else:
                        np.testing.assert_array_equal(np.asarray(u), np.asarray(v))  # bit for bit
            else:
                np.testing.assert_array_equal(x, y)

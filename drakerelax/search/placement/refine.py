"""The placement search's last step: a pattern search over the free pose coordinates
(x, y, z, yaw) around the best pose, the step halved when no neighbour improves."""

import numpy as np

from drakerelax.search.placement.poses import score, submit_all


def refine(best, lower, upper, settings, objective, executor, task, record, samples):
    """Pattern search over the free pose coordinates around ``best``: ± step on each,
    the best improvement taken, the step halved when none improves."""
    free = np.flatnonzero(upper > lower)
    if not free.size or settings.refine_rounds == 0:
        return best
    # Start at the sample spacing's half: about range / (2 · samples^(1/d)).
    step = (upper - lower) / (2.0 * max(samples, 1) ** (1.0 / free.size))
    rounds = 0
    tried = {_key(p) for p in _poses_of(best)}
    while rounds < settings.refine_rounds:
        centre = np.append(best.position, best.yaw_deg)
        candidates = []
        for k in free:
            for sign in (-1.0, 1.0):
                pose = centre.copy()
                pose[k] = np.clip(pose[k] + sign * step[k], lower[k], upper[k])
                if _key(pose) not in tried:
                    tried.add(_key(pose))
                    candidates.append(pose)
        outcomes = submit_all(executor, [task(p, best.u) for p in candidates])
        trial = [record(p, "refine", v) for p, v in zip(candidates, outcomes)]
        better = min(trial, key=lambda p: score(p, objective), default=None)
        if better is not None and score(better, objective) < score(best, objective):
            best = better
        else:
            step = step / 2.0
            rounds += 1
    return best


def _poses_of(placement):
    return [np.append(placement.position, placement.yaw_deg)]


def _key(pose):
    return tuple(np.round(np.asarray(pose, float), 9))

"""Multi-resolution wake: old particles merged into fewer, larger ones.

The wake's far part sets the inflow through the disk (its induced velocity at the rotor)
and, in ground effect, the wall jet; it does not need the resolution of the near wake,
whose tip vortex passes the next blade. Particles whose age passes `merge_age_revs`
(in the strips inboard of the outermost, `inboard_merge_age_revs` when it is set: the
inboard sheet can be merged long before the tip vortex) are merged in groups: those of
one blade and one span strip that left the trailing edge within the same `merge_steps` time
steps (a piece of the wake of length ~ merge_steps azimuth steps along the stream and one
strip across it). A group of particles i becomes one particle with

    alpha     = sum_i alpha_i                               (total vorticity: exact)
    x         = sum_i w_i x_i,  w_i = |alpha_i| / sum |alpha|  (centre of vorticity)
    sigma^2   = sum_i w_i (sigma_i^2 + |x_i - x|^2)          (second moment of the group)

so the total strength and the |alpha|-weighted first moment are conserved, and the core
grows to cover the group's extent, which keeps the overlap of neighbouring merged
particles (their spacing is about the group's length). The birth time is the weighted
mean birth, which the fading over the last revolution of wake age uses.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def _merge(step_index, steps_per_rev, merge_age_revs, merge_steps, pos, alpha, sigma, birth, blade, span, merged,
           inboard_age_revs, tip_span):
    """(the slots of the merged particles, the mask of the particles that stay, their new
    (positions, strengths, cores, births)), or None when nothing merges."""
    if sigma.shape[0] == 0:
        return None
    f8 = np.float64
    found, slot, keep, centre, new_alpha, new_sigma, new_birth = _merged_groups(
        int(step_index), int(steps_per_rev), float(merge_age_revs), int(merge_steps), np.asarray(pos, dtype=f8),
        np.asarray(alpha, dtype=f8), np.asarray(sigma, dtype=f8), np.asarray(birth, dtype=f8),
        np.asarray(blade, dtype=np.int64), np.asarray(span, dtype=np.int64), np.asarray(merged, dtype=np.bool_),
        float(inboard_age_revs), int(tip_span))
    if not found:
        return None
    return slot, keep, (centre, new_alpha, new_sigma, new_birth)


@njit(cache=True, nogil=True)
def _merged_groups(step_index, steps_per_rev, merge_age_revs, merge_steps, pos, alpha, sigma, birth, blade, span,
                   merged, inboard_age_revs, tip_span):
    """The merge, compiled without fast-math: every sum runs over a group's members in the
    particles' order from 0.0, as np.bincount's did, and each value is rounded as the numpy
    expressions were, so runs repeat their bits. Particles of strip tip_span (and any
    outboard of it) merge at merge_age_revs, the others at inboard_age_revs."""
    n = sigma.shape[0]
    group = np.empty(n, np.int64)
    ready = np.zeros(n, np.bool_)
    k = 0
    for i in range(n):
        group[i] = np.int64(math.floor(birth[i] / merge_steps))
        # a group is complete once its last possible member has left the trailing edge;
        # it is merged when that member is its strip's merge age old
        age = merge_age_revs if span[i] >= tip_span else inboard_age_revs
        ready[i] = (not merged[i]) and (step_index - (group[i] + 1) * merge_steps >= age * steps_per_rev)
        if ready[i]:
            k += 1
    none = (False, np.zeros(0, np.int64), np.ones(n, np.bool_), np.zeros((3, 0)), np.zeros((3, 0)), np.zeros(0),
            np.zeros(0))
    if k < 2:
        return none
    idx = np.nonzero(ready)[0]
    g = group[idx]
    b = blade[idx]
    s = span[idx]
    b_range = b.max() - b.min() + 1
    s_range = s.max() - s.min() + 1
    # one integer per (group, blade, span strip)
    key = ((g - g.min()) * b_range + (b - b.min())) * s_range + (s - s.min())
    order = np.argsort(key, kind="mergesort")  # stable: a run's first is its first member
    inverse = np.empty(k, np.int64)
    first = np.empty(k, np.int64)
    ng = 0
    for j in range(k):
        i = order[j]
        if j == 0 or key[i] != key[order[j - 1]]:
            first[ng] = i
            ng += 1
        inverse[i] = ng - 1
    if ng == k:
        return none
    w = np.empty(k)
    wsum = np.zeros(ng)
    count = np.zeros(ng, np.int64)
    for j in range(k):
        p = idx[j]
        w[j] = math.sqrt((alpha[0, p] * alpha[0, p] + alpha[1, p] * alpha[1, p]) + alpha[2, p] * alpha[2, p])
        wsum[inverse[j]] += w[j]
        count[inverse[j]] += 1
    # a group whose strengths are all zero is weighted equally
    wsafe = np.empty(k)
    for j in range(k):
        q = inverse[j]
        wsafe[j] = w[j] / wsum[q] if wsum[q] > 0.0 else 1.0 / count[q]
    new_alpha = np.zeros((3, ng))
    centre = np.zeros((3, ng))
    for j in range(k):
        p = idx[j]
        q = inverse[j]
        for c in range(3):
            new_alpha[c, q] += alpha[c, p]
            centre[c, q] += wsafe[j] * pos[c, p]
    new_s2 = np.zeros(ng)
    new_birth = np.zeros(ng)
    for j in range(k):
        p = idx[j]
        q = inverse[j]
        d0 = pos[0, p] - centre[0, q]
        d1 = pos[1, p] - centre[1, q]
        d2 = pos[2, p] - centre[2, q]
        d = (d0 * d0 + d1 * d1) + d2 * d2
        new_s2[q] += wsafe[j] * (sigma[p] * sigma[p] + d)
        new_birth[q] += wsafe[j] * birth[p]
    new_sigma = np.sqrt(new_s2)
    # the merged particle takes the slot of its group's first member; the others go
    slot = np.empty(ng, np.int64)
    keep = np.ones(n, np.bool_)
    for j in range(k):
        keep[idx[j]] = False
    for q in range(ng):
        slot[q] = idx[first[q]]
        keep[slot[q]] = True
    return True, slot, keep, centre, new_alpha, new_sigma, new_birth


def merge_particles(step_index: int, steps_per_rev: int, merge_age_revs: float, merge_steps: int, p,
                    inboard_merge_age_revs: float | None = None, tip_span: int | None = None):
    """Merge the groups of particles p (a ParticleArrays, wake/particles.py) that have just
    become old enough: (the particles after merging, the number removed).

    With inboard_merge_age_revs, the particles of the strips inboard of strip tip_span (the
    outermost strip: n_spanwise - 1; the hub strip is -1) merge at that age and those of
    strip tip_span at merge_age_revs (None: never); without it every strip merges at
    merge_age_revs.

    Particles already the result of a merge (p.merged) stay as they are. Particles keep
    their order, merged ones take the place of their group's first member, so the result
    is deterministic. A merged particle starts a new velocity history (it is a new element
    for the multistep integrators); the others keep theirs."""
    if inboard_merge_age_revs is None:
        inboard, tip_span = merge_age_revs, 0
    elif tip_span is None:
        raise ValueError("merge_particles: inboard_merge_age_revs needs tip_span, the outermost strip's index")
    else:
        inboard = inboard_merge_age_revs
    if merge_age_revs is None:
        merge_age_revs = math.inf
    found = _merge(step_index, steps_per_rev, merge_age_revs, merge_steps, p.pos, p.alpha, p.sigma, p.birth,
                   p.blade, p.span, p.merged, inboard, tip_span)
    if found is None:
        return p, 0
    slot, keep, values = found
    arrays = p._replace(pos=p.pos.copy(), alpha=p.alpha.copy(), sigma=p.sigma.copy(), birth=p.birth.copy(),
                        merged=p.merged.copy(), history_steps=p.history_steps.copy())
    for name, value in zip(("pos", "alpha", "sigma", "birth"), values):
        getattr(arrays, name)[..., slot] = value
    arrays.merged[slot] = True
    arrays.history_steps[slot] = 0
    return arrays.select(keep), p.sigma.shape[0] - int(np.count_nonzero(keep))

"""A generic emcee wrapper: ensemble sampling to a stated convergence criterion.

Knows nothing about surfaces: it takes a vectorised ``log_probability(theta)``, initial
walker positions and a mode-labelling function (for the mode-jump proposal), and returns the
chain with its diagnostics.

Multimodality: emcee's stretch move does not carry walkers between separated modes, so a
share of the moves can be Metropolis-Hastings steps with an *independence proposal* supplied
by the caller (an object with ``sample(n, random)`` and ``logpdf(x)``), through emcee's own
:class:`emcee.moves.MHMove`. The acceptance is computed from ``log_probability``, so the
chain converges to it whatever the proposal; a proposal that covers every mode lets the
walkers' shares of the modes reach the posterior mode probabilities.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError

__all__ = ["SamplerResult", "run_ensemble"]


def _independence_move(proposal):
    import emcee  # imported here: the CLI's fast commands never load it

    def get_proposal(coords, random):
        new = proposal.sample(len(coords), random)
        old_lp, new_lp = proposal.logpdf(coords), proposal.logpdf(new)
        # Both -inf: the proposal cannot return; reject (a nan factor would do so noisily).
        return new, np.where(np.isneginf(old_lp), -np.inf, old_lp - new_lp)

    return emcee.moves.MHMove(get_proposal)


@dataclass(frozen=True)
class SamplerResult:
    """Chains and diagnostics of one run.

    Attributes
    ----------
    chain : (steps, walkers, D) ndarray
        Positions after burn-in.
    log_prob : (steps, walkers) ndarray
        Log-probability at those positions.
    tau : (D,) ndarray
        Integrated autocorrelation time per coordinate (steps).
    acceptance : float
        Mean acceptance fraction over the walkers.
    burn_in, steps : int
        Discarded and kept steps.
    converged : bool
        Whether ``steps >= tau_multiple * max(tau)``.
    tau_multiple : float
        The criterion used.
    """

    chain: np.ndarray
    log_prob: np.ndarray
    tau: np.ndarray
    acceptance: float
    burn_in: int
    steps: int
    converged: bool
    tau_multiple: float

    def flat(self, thin=1):
        """All kept samples, ``(n, D)``."""
        return self.chain[::thin].reshape(-1, self.chain.shape[-1])


def run_ensemble(log_probability, initial, seed, proposal=None, tau_multiple=50, min_steps=150,
                 max_steps=20000, burn_in=50, jump_fraction=0.8):
    """Sample ``log_probability`` with emcee until the chain is ``tau_multiple`` τ long.

    Parameters
    ----------
    log_probability : callable
        Vectorised: ``(W, D) -> (W,)``; ``-inf`` outside the support.
    initial : (W, D) ndarray
        Starting positions (finite log-probability each).
    seed : int
        Seed of emcee's random state (the run is reproducible).
    proposal : object, optional
        Independence proposal with ``sample(n, random) -> (n, D)`` and ``logpdf((n, D))``,
        used for ``jump_fraction`` of the moves.
    tau_multiple : float
        Required chain length after burn-in, in units of the largest autocorrelation time.
    min_steps, max_steps : int
        Bounds on the kept steps. The first check of the criterion comes after ``burn_in +
        min_steps`` steps; each further run is as long as the last estimate of τ says is still
        missing (plus 10 %), so the chain is about as long as the criterion needs.
    burn_in : int
        Steps discarded at the start (raised to 5 τ if that is longer). The walkers start
        inside the modes, drawn from the exact grid posterior (only the modes' shares are off),
        so a short burn-in suffices.
    jump_fraction : float
        Share of the moves that use ``proposal`` (the rest are emcee's stretch move). With the
        assessment's proposal (the grid posterior's shape, acceptance ~0.5) 0.8 gives τ ≈ 3
        steps against ≈ 4.5 at 0.5, measured over prior draws (benchmarks/assess.py).

    Returns
    -------
    SamplerResult
        ``converged`` is False when ``max_steps`` was reached first; the caller reports it.
    """
    import emcee

    initial = np.asarray(initial, dtype=float)
    lp0 = log_probability(initial)
    if not np.all(np.isfinite(lp0)):
        raise PhasefitError(f"initial walker positions outside the posterior support: "
                            f"{initial[~np.isfinite(lp0)][0]}")
    walkers, dim = initial.shape
    moves = [(emcee.moves.StretchMove(), 1.0)]
    if proposal is not None:
        moves = [(emcee.moves.StretchMove(), 1 - jump_fraction),
                 (_independence_move(proposal), jump_fraction)]
    sampler = emcee.EnsembleSampler(walkers, dim, log_probability, moves=moves, vectorize=True)
    sampler.random_state = np.random.RandomState(seed).get_state()
    min_steps = min(min_steps, max_steps)
    try:
        state = sampler.run_mcmc(initial, burn_in + min_steps, progress=False)
    except ValueError as exc:          # e.g. a degenerate starting ensemble
        raise PhasefitError(f"the sampler could not start: {exc}") from None
    while True:
        # tol=0: emcee's own length check would log a warning; the criterion is applied here.
        tau = emcee.autocorr.integrated_time(sampler.get_chain(discard=burn_in), tol=0)
        burn = max(burn_in, int(np.ceil(5 * np.max(tau))))
        kept = sampler.iteration - burn
        needed = max(min_steps, tau_multiple * np.max(tau))
        if kept >= needed or sampler.iteration >= burn + max_steps:
            break
        # What τ says is missing, with a margin (τ grows as the chain does) and a floor that
        # keeps the number of checks small; never past max_steps.
        more = max(int(np.ceil(1.1 * needed - kept)), min_steps // 4)
        more = min(more, burn + max_steps - sampler.iteration)
        state = sampler.run_mcmc(state, more, progress=False)
    converged = kept >= tau_multiple * np.max(tau)
    return SamplerResult(chain=sampler.get_chain(discard=burn), log_prob=sampler.get_log_prob(discard=burn),
                         tau=np.asarray(tau), acceptance=float(np.mean(sampler.acceptance_fraction)),
                         burn_in=burn, steps=kept, converged=bool(converged),
                         tau_multiple=tau_multiple)

"""Car dynamics: state (x, y, v, alpha), control (a, omega), semi-implicit Euler with linear friction.

    v' = v + dt (a - friction v);  alpha' = alpha + dt omega;  x' = x + dt v' cos(alpha');  y' = y + dt v' sin(alpha')

Semi-implicit (the position moves with the *updated* speed and heading) rather than explicit Euler: with
explicit Euler the last control of a T-step plan changes no position, so it enters no feature but the
control cost, whose curvature near zero is ~1e-6; the best response is then undetermined along it (a
singular Hessian, and Newton converging linearly). With this update every control moves the next state.

alpha = pi/2 drives up the road (+y). Speeds are floored at `min_speed` (default 0): a car brakes to a
stop but cannot reverse. Nothing in the paper's features forbids v < 0, and behind a static truck an
unconstrained car backs away from it; the floor is the physical rule (brakes do not drive backwards).
The floor is smooth, ``v' = m + softplus(k (v_raw - m)) / k`` with sharpness k = 100 per unit speed: a hard
clamp puts the optimum of a braking car on a kink where Newton cannot converge (measured: best responses
stalling at max_iter), and above m + 0.4 the softplus equals v_raw to the last bit (exp(-40) ~ 4e-18).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

DTYPE = torch.float64
X, Y, V, A = 0, 1, 2, 3  # state indices


@dataclass(frozen=True)
class Dynamics:
    """Discrete-time car model shared by every vehicle of a scenario."""

    dt: float = 0.1
    friction: float = 1.0
    min_speed: float | None = 0.0
    floor_sharpness: float = 100.0

    def rollout(self, x0: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
        """States x_1..x_T (shape (..., T, 4)) reached from x0 (..., 4) under controls u (..., T, 2).

        Heading and position are cumulative sums and speed a closed-form linear recurrence (one matrix
        product); where the speed floor binds the speed comes from the T-step floored recurrence.
        """
        dt = self.dt
        a, omega = u[..., 0], u[..., 1]
        v_next = self._speeds(x0[..., V], a)  # v_1..v_T
        alpha_next = x0[..., A, None] + dt * torch.cumsum(omega, dim=-1)  # alpha_1..alpha_T
        # Semi-implicit Euler: position t+1 moves with the speed and heading of time t+1.
        x_next = x0[..., X, None] + dt * torch.cumsum(v_next * torch.cos(alpha_next), dim=-1)
        y_next = x0[..., Y, None] + dt * torch.cumsum(v_next * torch.sin(alpha_next), dim=-1)
        return torch.stack([x_next, y_next, v_next, alpha_next], dim=-1)

    def _speeds(self, v0: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        """Speeds v_1..v_T (..., T) from v0 (...) under accelerations a (..., T), floored at min_speed."""
        T, decay = a.shape[-1], 1.0 - self.dt * self.friction
        k = torch.arange(T, dtype=a.dtype)
        # v_t = decay^t v0 + dt sum_{j<t} decay^(t-1-j) a_j  (t = 1..T): a lower-triangular matrix product
        expo = (k[:, None] - k[None, :]).clamp(min=0)
        lower = torch.tril(torch.full((T, T), decay, dtype=a.dtype) ** expo) * self.dt
        v = v0[..., None] * decay ** (k + 1) + a @ lower.T
        if self.min_speed is None:
            return v
        m, k = self.min_speed, self.floor_sharpness
        near = (v < m + 40.0 / k).any(-1, keepdim=True)  # rows where the floor changes any bit
        # The floored recurrence for every row, kept only where it matters: a masked choice rather than a
        # data-dependent branch, so the function traces to one graph (planning/kernels.py).
        speeds, vt = [], v0
        for t in range(T):
            vt = m + torch.nn.functional.softplus(k * (decay * vt + self.dt * a[..., t] - m)) / k
            speeds.append(vt)
        return torch.where(near, torch.stack(speeds, dim=-1), v)  # per row: a member's batch-mates don't matter

    def step(self, x: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
        """One step: x (..., 4), u (..., 2) -> next state (..., 4)."""
        return self.rollout(x, u[..., None, :])[..., 0, :]

    def constant_velocity_controls(self, x: torch.Tensor, horizon: int) -> torch.Tensor:
        """Controls (..., T, 2) that keep the current speed and heading (a = friction v, omega = 0)."""
        a = (self.friction * x[..., V]).clamp(min=0.0)
        u = torch.zeros(*x.shape[:-1], horizon, 2, dtype=x.dtype)
        u[..., 0] = a[..., None]
        return u


def shift(plan: torch.Tensor) -> torch.Tensor:
    """Receding-horizon warm start of a plan (B, T, 2): drop the executed first control, repeat the last one."""
    return torch.cat([plan[:, 1:], plan[:, -1:]], dim=1)

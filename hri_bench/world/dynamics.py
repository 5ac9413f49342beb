"""Car dynamics: state (x, y, v, alpha), control (a, omega), semi-implicit Euler with linear friction.

    v' = v + dt (a - friction v);  alpha' = alpha + dt omega;  x' = x + dt v' cos(alpha');  y' = y + dt v' sin(alpha')

Semi-implicit (the position moves with the *updated* speed and heading) rather than explicit Euler: with
explicit Euler the last control of a T-step plan changes no position, so it enters no feature but the
control cost, whose curvature near zero is ~1e-6; the best response is then undetermined along it (a
singular Hessian, and Newton converging linearly). With this update every control moves the next state.

alpha = pi/2 drives up the road (+y). Speeds are floored at `min_speed` (default 0): a car brakes to a
stop but cannot reverse. Nothing in the paper's features forbids v < 0, and behind a static truck an
unconstrained car backs away from it; the floor is the physical rule (brakes do not drive backwards).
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

    def rollout(self, x0: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
        """States x_1..x_T (shape (..., T, 4)) reached from x0 (..., 4) under controls u (..., T, 2).

        Heading and position are cumulative sums (no Python loop); speed is a T-step recurrence because
        of the floor (T is the planning horizon, 5).
        """
        dt = self.dt
        a, omega = u[..., 0], u[..., 1]
        speeds = []
        v = x0[..., V]
        decay = 1.0 - dt * self.friction
        for t in range(u.shape[-2]):
            v = decay * v + dt * a[..., t]
            if self.min_speed is not None:
                v = torch.clamp(v, min=self.min_speed)
            speeds.append(v)
        v_next = torch.stack(speeds, dim=-1)  # v_1..v_T
        alpha_next = x0[..., A, None] + dt * torch.cumsum(omega, dim=-1)  # alpha_1..alpha_T
        # Semi-implicit Euler: position t+1 moves with the speed and heading of time t+1.
        x_next = x0[..., X, None] + dt * torch.cumsum(v_next * torch.cos(alpha_next), dim=-1)
        y_next = x0[..., Y, None] + dt * torch.cumsum(v_next * torch.sin(alpha_next), dim=-1)
        return torch.stack([x_next, y_next, v_next, alpha_next], dim=-1)

    def step(self, x: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
        """One step: x (..., 4), u (..., 2) -> next state (..., 4)."""
        return self.rollout(x, u[..., None, :])[..., 0, :]

    def constant_velocity_controls(self, x: torch.Tensor, horizon: int) -> torch.Tensor:
        """Controls (..., T, 2) that keep the current speed and heading (a = friction v, omega = 0)."""
        a = (self.friction * x[..., V]).clamp(min=0.0)
        u = torch.zeros(*x.shape[:-1], horizon, 2, dtype=x.dtype)
        u[..., 0] = a[..., None]
        return u

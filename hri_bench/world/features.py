"""The paper's per-step features of one car, batched over any leading dimensions and the horizon T.

Features are evaluated on the post-control state x_{t+1} with control u_t (as in the original
simulator). All are written as rewards to be *maximised*: costs get negative weights in the config.

- ``car``      sum over other vehicles of an (unnormalised) Gaussian of their position around this car's
               position: ``exp(-d_across^2 / 2 s_across^2 - d_along^2 / 2 s_along^2)``. The ToM model is
               isotropic (s_along = s_across = sigma_car); elongated contours are the `nonisotropic` human.
               Axes are the road's (lane-aligned), so the feature is cheap and smooth.
- ``lane``     sum over lane edges of ``exp(-(x - edge)^2 / 2 sigma_lane^2)`` (stay in the middle of a lane).
- ``progress`` ``y_{t+1} - y_t`` (forward progress).
- ``control``  ``exp((a - a_max)/s) + exp((-a - a_max)/s) + exp((w - w_max)/s) + exp((-w - w_max)/s)``; the
               paper writes the one-sided form, but both signs of steering and braking must be bounded.
- ``offroad``  ``exp((R_l - x)/s_w) + exp((x - R_r)/s_w)``: walls beyond the road edges.
- ``truck``    (robot) Gaussian cost of the trucks ahead, elongated along the lane by their length.
- ``effort``   ``a^2 + w^2``: quadratic control effort, used only where control bounds are removed
               (scenario ``merge_unbounded``), so that plans stay finite; weight 0 elsewhere.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import torch

from hri_bench.world.road import Road

FEATURE_NAMES = ("car", "lane", "progress", "control", "offroad", "truck", "effort")


@dataclass(frozen=True)
class FeatureParams:
    """Shape constants of the features (the weights live elsewhere)."""

    sigma_car_along: float = 0.05
    sigma_car_across: float = 0.05
    car_offset_along: float = 0.0  # centre of the car Gaussian, ahead (+) of the other car (aggressive human)
    sigma_lane: float = 0.0325
    wall_scale: float = 0.01
    control_scale: float = 0.05
    a_max: float = 1.0
    w_max: float = 1.0
    sigma_truck_along: float = 0.12
    sigma_truck_across: float = 0.04

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, int | float) or value != value or abs(value) == float("inf"):
                raise ValueError(f"feature parameter {f.name} must be a finite number, got {value!r}")
            if f.name != "car_offset_along" and value <= 0:
                raise ValueError(f"feature parameter {f.name} must be > 0, got {value}")


def gaussian_2d(d_across: torch.Tensor, d_along: torch.Tensor, s_across: float, s_along: float) -> torch.Tensor:
    """Unnormalised 2-D Gaussian with axes across and along the lane."""
    return torch.exp(-0.5 * ((d_across / s_across) ** 2 + (d_along / s_along) ** 2))


def car_features(
    names: tuple[str, ...],
    p: FeatureParams,
    road: Road,
    states: torch.Tensor,
    y_prev: torch.Tensor,
    controls: torch.Tensor,
    cars: torch.Tensor | None = None,
    car_mask: torch.Tensor | None = None,
    trucks: torch.Tensor | None = None,
    trucks_in_car: bool = False,
) -> torch.Tensor:
    """Features (..., T, len(names)) of one car.

    states (..., T, 4) post-control states x_1..x_T; y_prev (..., T) the y of x_0..x_{T-1};
    controls (..., T, 2); cars (..., T, K, 2) positions of other cars at the same steps (None: none);
    car_mask (..., T, K) multiplies each other car's Gaussian (visibility; None: all seen);
    trucks (..., T, M, 2) truck positions at the same steps; with trucks_in_car they also count as other
    vehicles in ``car`` (with the truck's shape), which is how the human sees them.
    """
    x, y = states[..., 0], states[..., 1]
    out = []
    for name in names:
        if name == "car":
            if cars is None:
                f = torch.zeros_like(x)
            else:
                d_across = cars[..., 0] - x[..., None]
                d_along = cars[..., 1] + p.car_offset_along - y[..., None]
                g = gaussian_2d(d_across, d_along, p.sigma_car_across, p.sigma_car_along)
                if car_mask is not None:
                    g = g * car_mask
                f = g.sum(-1)
            if trucks_in_car and trucks is not None:
                f = f + _truck_gaussians(p, x, y, trucks)
        elif name == "lane":
            edges = torch.tensor(road.edges, dtype=x.dtype)
            f = torch.exp(-0.5 * ((x[..., None] - edges) / p.sigma_lane) ** 2).sum(-1)
        elif name == "progress":
            f = y - y_prev
        elif name == "control":
            bounds = torch.tensor([p.a_max, p.w_max], dtype=x.dtype)
            both = torch.cat([controls - bounds, -controls - bounds], dim=-1)  # (a, w, -a, -w) past bounds
            f = torch.exp(both / p.control_scale).sum(-1)
        elif name == "offroad":
            f = torch.exp(torch.stack([road.left - x, x - road.right], dim=-1) / p.wall_scale).sum(-1)
        elif name == "truck":
            if trucks is None:
                f = torch.zeros_like(x)
            else:
                f = _truck_gaussians(p, x, y, trucks)
        elif name == "effort":
            f = (controls**2).sum(-1)
        else:
            raise ValueError(f"unknown feature {name!r}; known features: {', '.join(FEATURE_NAMES)}")
        out.append(f)
    return torch.stack(out, dim=-1)


def _truck_gaussians(p: FeatureParams, x: torch.Tensor, y: torch.Tensor, trucks: torch.Tensor) -> torch.Tensor:
    g = gaussian_2d(trucks[..., 0] - x[..., None], trucks[..., 1] - y[..., None],
                    p.sigma_truck_across, p.sigma_truck_along)
    return g.sum(-1)

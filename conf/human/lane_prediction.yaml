# "Lane-Prediction": conservative. The human no longer gets the robot's plan (it extrapolates the robot at
# constant velocity) and swerves out of its lane when the robot angles itself toward that lane.
defaults:
  - default
  - _self_
name: lane_prediction
model: plan              # true model: its current plan (like ToM's); rollout = its closed loop, ~5-30x slower
swerve:
  threshold: 0.05        # rad (~3 deg) of robot heading toward the human's lane: "angles itself slightly"
  sharpness: 200.0       # gate = sigmoid(sharpness (angle - threshold)): 0.01 rad wide
  window: 0.5            # the robot counts within this distance along the road (ahead or behind)
  weight: 3000.0         # pull -weight (x - x_target)^2 per step to the next lane centre: beats a truck ahead there

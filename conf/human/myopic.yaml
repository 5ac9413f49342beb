# "Myopic": the default human, but planning one step ahead (T = 1) instead of T = 5. Its true model for the
# oracle is its own closed loop over the planner horizon (receding 1-step best responses).
defaults:
  - default
  - _self_
name: myopic
horizon: 1
model: rollout           # true model: its closed loop over the planner horizon (a 1-step plan predicts too little)

# Nested planner (outer L-BFGS over the robot plan, inner Newton best response, implicit gradient).
horizon: 5               # T = 5 (paper)
outer_gtol: 1.0e-4       # stop when max |d R_R / d u_R| < this
outer_ftol: 1.0e-9       # ... or when a step improves R_R by less than this relative amount (SciPy factr rule)
outer_max_iter: 50
memory: 10               # L-BFGS curvature pairs (SciPy default)
initial_step: 0.5        # length of the first (steepest-descent) step
inner_tol: 1.0e-8        # Newton stops at max |d R_H / d u_H| < this: keeps the outer line search clean
inner_max_iter: 50
starts: [warm, left]     # multi-start: shifted previous plan and a steer-left plan, best kept (brake never won)
extra_start_max_iter: 4  # L-BFGS iterations of every start but the first, per step (null: outer_max_iter); README "Planner speed"
extra_start_screen: 1.0  # an extra start stops once its predicted robot reward trails the first start's by more than
                         # this: multi-start 1.4x a single start instead of 2.5x, the oracle's plans unchanged (README
                         # "Planner speed", benchmarks/results/starts_screen.txt). null: never (the paper-scale study's
                         # planner, sweeps/scale/paper.yaml); at null it is left out of every hash (resume.HASH_NEUTRAL)
first_human_warm: constant_velocity  # where the human's solves of an episode's first step start, the simulated
                         # human's and every model's alike (so the oracle stays exact): constant_velocity (its
                         # constant-velocity plan, as every trial so far), or response (its plan if the robot kept its
                         # velocity, solved once from constant velocity: an episode's first plan step 2.5-6x cheaper,
                         # some episodes' human plans differ; README "Planner speed", benchmarks/results/first_warm.txt).
                         # At constant_velocity it is left out of every hash (resume.HASH_NEUTRAL).
steer_rate: 0.5          # omega of the "left"/"right" start plans
brake_accel: -1.0        # a of the "brake" start plan
precondition: true       # variable-metric L-BFGS: initial inverse Hessian from the direct Hessian of R_R each iteration
min_curvature: 1.0e-3     # eigenvalue floor of that preconditioner (indefinite directions are reflected)
compile: ${oc.decode:${oc.env:HRI_BENCH_COMPILE,true}}   # hot kernels compiled ahead of time and cached in <cache_dir>/kernels
                         # (planning/kernels.py); false: eager, same numbers up to rounding. The test suite sets
                         # HRI_BENCH_COMPILE=false (tests/conftest.py) except where it tests the compiled path.

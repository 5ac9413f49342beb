# Black-box model-based, off-policy (paper "MB-OFF"): an MLP u_H = f(H_R, H_H, x_R, x_H, u_R) pre-trained on
# isolation data (data.isolation), then fitted on n_samples off-policy steps (data.off_policy, the same data
# as tom). The robot plans through it with the trial's planner. mb_on / mb_i / mb_n extend this file.
name: mb_off
network:
  hidden: [128, 128, 128]  # three fully connected ReLU layers of 128 (paper), then a linear output layer
  history: 5               # K: executed control pairs of both cars fed as H_R, H_H (paper: "finite"; here = T)
training:                  # Adam on the squared error of the T x 2 human controls, standardised
  lr: 1.0e-3               # Adam's default step size ...
  lr_final: 1.0e-5         # ... decayed (cosine) to this over each fit: fits end settled, not mid-spike (training.py)
  batch_size: 64
  pretrain_epochs: 200     # on the isolation data
  epochs: 200              # each fit on interaction data (all of it so far)
  weight_decay: 0.0        # plain Adam (paper); > 0 adds L2 on the weights
  min_std: 0.05            # floor of the standardisation std: inputs the data never varied stay moderate
  init: pretrained         # each fit starts from the pre-trained weights; `previous`: from the last fit
  mix_isolation: true      # keep the isolation data in every fit's training set

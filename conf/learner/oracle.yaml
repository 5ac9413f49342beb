# Plans with the ground-truth human's own model: the ceiling (u_R*(f_GT)). Uses no data.
name: oracle

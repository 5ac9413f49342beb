# "Obstructed-View": cars outside a double cone (front and back along the human's heading) are hidden from
# the human (absent from its car-proximity feature). Trucks stay visible. See hri_bench/humans/obstructed_view.py.
defaults:
  - default
  - _self_
name: obstructed_view
view:
  vertex_angle_deg: 45.0   # paper: vertex angle of the double cone
  sharpness: 50.0          # mask = sigmoid(sharpness (cos^2 theta - cos^2 22.5 deg)): ~4 deg wide transition

# Predicts that the human keeps its speed and heading: the no-influence baseline. Uses no data.
name: constant_velocity

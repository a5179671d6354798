"""Distractors: moving cylinders that only the camera sees, drawn alike by the 2-D world and the pybullet twin."""

DISTRACTOR_RADIUS, DISTRACTOR_HEIGHT, DISTRACTOR_RGB = 0.15, 0.6, (230, 120, 20)

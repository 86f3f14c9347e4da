"""The kinematics layer: target postures by Gauss-Newton IK (``posture``) and smooth
joint-space motions and the swing path (``motion``)."""

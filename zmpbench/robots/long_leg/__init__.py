"""``long_leg``: HOAP-2 with 20 % longer legs, the second robot behind the seam.

What: HOAP-2 (:data:`~zmpbench.robots.hoap2.params.HOAP2`) with thigh and shank 0.12 m instead of
0.1 m (hip-ankle reach 0.24 m instead of 0.2 m, hip to sole 0.277 m instead of 0.237 m). The
thigh and shank links (``{R,L}LEG3``, ``{R,L}LEG4``) are stretched along their length with the
same mass per length (:meth:`~zmpbench.robots.model.MassProps.stretched_z`): mass x 1.2 (each
leg +0.145 kg, the robot 7.4098 kg instead of 7.1200 kg), CoM along the link x 1.2, second
moments of the mass along the link x 1.2^3 and across it x 1.2 (the inertia tensor follows from
them, and stays physical); their collision boxes are 1.2 times as tall. Everything else is
HOAP-2's: hip spacing 0.078 m, ankle-to-sole 0.037 m, sole 0.098 x 0.063 m and its pads, joint
ranges, pelvis, chest, arms, head, actuators, and the same crouch (knees 70 deg, hips -35 deg,
ankles -37 deg, pelvis pitched 2 deg forward), inside the same joint ranges.

Why: it changes the quantity a ZMP walking pattern generator depends on most, the CoM height
(H = 0.2578 m instead of 0.2363 m with the same crouch, +9.1 %, so the LIPM time constant
sqrt(H / g) grows by 4.4 %; less than the legs, because the heavier legs lower the CoM in the
pelvis frame from 0.036 to 0.025 m above the hips), and the leg length that sets the reachable
steps, while the feet (support polygon, sensor pads), the step width, the upper body and the
crouch's share of the reach (the hip-ankle distance is cos 35 deg of thigh + shank on both)
stay the same: comparing the generators on both robots isolates height and leg length. And it
proves the seam: it is built by the same URDF builder, solved by the same kinematics and found
through the same registry as HOAP-2. It is not a real robot.
"""

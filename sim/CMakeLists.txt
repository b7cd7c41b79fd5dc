# ODE simulation of a URDF arm: world, servo, tasks, camera.

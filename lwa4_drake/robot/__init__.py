"""The arm: its URDF, the MultibodyPlant, joint limits and link capsules, the paper's DH table, the serial chain's kinematics (eq. 4), `lwa4-sim info`."""

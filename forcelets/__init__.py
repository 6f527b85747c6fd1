"""The attractor dynamics: one module per constraint (forcelet), their composition and the integrator."""

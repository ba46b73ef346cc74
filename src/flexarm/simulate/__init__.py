"""Time-domain simulation of the closed loop (issue 5): modal, product and finite-element engines."""

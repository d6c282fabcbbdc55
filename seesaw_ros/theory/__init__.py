"""Theory: linear stability (eigenvalues and harmonic balance), optimum tuning, asymptotics."""

"""The model learned from every attempt: training samples, the network, its quality (Eqs. 4-11)."""

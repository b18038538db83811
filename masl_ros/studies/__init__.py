"""The studies of the paper and beyond, run in-process and measured on held-out start offsets."""

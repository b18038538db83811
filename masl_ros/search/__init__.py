"""The search for better genes: gene space, scoring, the clan GA and other optimizers, the run."""

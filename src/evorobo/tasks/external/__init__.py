"""Genomes scored outside evorobo (your simulator, a Gymnasium environment, a real robot)."""

"""LAMMPS side-by-side benchmark (optional dependency): deck writers (decks) and runner (run)."""

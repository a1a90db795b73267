"""What a person reads: terminal text, JSON and the report folder, the report's plots, and the
paper's figures."""

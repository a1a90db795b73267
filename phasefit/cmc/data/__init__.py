"""Shipped CMC tables (ss_cmc.csv, ht_cmc.csv): see phasefit.cmc.tables."""

"""Studies: variants of a spec run in parallel (Dask), their tables, trends and data sets."""

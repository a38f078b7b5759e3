"""Input and output: tables of results (CSV, JSON), force tables, safe writing of files,
and the MJCF export for MuJoCo."""

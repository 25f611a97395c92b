"""Analyses of scenarios beyond running them, shared by the seeds: the knee position loop now (knee_loop/);
effort and identification later. Registered with the engine as a plug-in (analyses/plugin.py)."""

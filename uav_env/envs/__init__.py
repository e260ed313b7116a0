"""The Gymnasium envs: registration, the single and the vector env, their observation, the packed world table and
the compiled step kernels."""

# JupyterLab on this repository (`make lab` passes this file; Jupyter also reads it when started in the repository
# root): a notebook saved into notebooks/ is stripped of its outputs, so running a chapter and saving it leaves
# `git status` clean but for the cells the reader changed (priorlib.notebooks.strip_on_save). To keep a run's outputs,
# save a copy outside notebooks/ (File > Save Notebook As…), or read the executed copy the command line writes
# into data/executed/.
c = get_config()  # noqa: F821 - provided by Jupyter when it loads this file
c.ContentsManager.pre_save_hook = "priorlib.notebooks.strip_on_save"

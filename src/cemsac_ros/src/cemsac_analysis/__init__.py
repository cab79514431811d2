"""Reading, summarising and plotting cemsac training runs from their rosbags.

Modules:
  naming    the algorithms, tasks and profiles: display names, order, colours
  runs      load a run bag into a Run (config, learning curve, end state); BagError
  curves    learning curves of a group of runs on a common grid (mean, SD, runs left)
  stats     the final-score table (the paper's Table III) with Welch's t-tests
  plotting  the learning-curve figure (the paper's Fig. 2) and the live single-run figure
  cli       the command-line tools plot_runs, summarize_runs, make_test_bag
  live      the live_plot rospy node
  testing   a writer of synthetic run bags with the real cemsac_msgs types

Only `live` and `testing` need rospy / cemsac_msgs; the rest needs rosbag (which reads the
message definitions stored in each bag) and numpy/scipy/matplotlib.
"""

__version__ = '0.1.0'

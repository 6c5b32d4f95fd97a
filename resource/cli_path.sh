# generated from the package: put share/bumper_mdp/bin on the PATH
export PATH="$COLCON_CURRENT_PREFIX/share/bumper_mdp/bin${PATH:+:$PATH}"

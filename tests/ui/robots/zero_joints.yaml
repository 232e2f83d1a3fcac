name: bad_robot
convention: modified
joints: []

sim: [1, 2

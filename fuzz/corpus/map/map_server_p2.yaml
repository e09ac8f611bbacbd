image: map.pgm
resolution: 0.1
origin: [-1.0, -2.0, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

#%IMAGE%
P2
# a 4 x 3 map
4 3
255
0 254 205 254
254 254 0 254
205 205 254 0

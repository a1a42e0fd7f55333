% Two stacks of blocks: on(X, Y) when block X rests directly on block Y.
%   b1        b5
%   b2        b6
%   b3        b7
%   b4
on(b1, b2). on(b2, b3). on(b3, b4).
on(b5, b6). on(b6, b7).
block(b1). block(b2). block(b3). block(b4). block(b5). block(b6). block(b7).
on(X,Y) :- length(_,100000000), fail.

% This file holds only comments.
/* A block comment,
   over two lines. */
% The end.

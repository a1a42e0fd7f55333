/* block
   comment */ a. % line comment
b /* inner */ :- c.
d.%glued

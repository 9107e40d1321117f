# included by include.in
print "inside part.inc, depth=${depth}"
variable depth string two
include inc/leaf.inc
print "back in part.inc"

jump SELF nolabel

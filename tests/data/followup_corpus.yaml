# Follow-up conversations on real photos (issue 16), scored turn by turn on the simulated
# outcome (physlayer_agent/conversations_eval.py; tests/test_followups.py).
# Photos ship with scikit-image; boxes are x0,y0,x1,y1 in photo px (the --object syntax).
# Each case: the first instruction (`text`), then `turns`, each a follow-up and what it must do
# to the simulated motion of the target, compared with the turn shown before it:
#   slower / faster: the target travels less / more (x0.9 / x1.1 or beyond)
#   reversed: the target's motion points the other way
#   moved: left|right|up|down -- the target travels that way a visible distance
#   targets: [ids] -- the plan acts on these objects
#   undo_to: N -- the motion is turn N's, exactly
#   inserted: true -- a new object is in the plan, and `keeps` (an id) still moves as before
version: 1
scenes:
  coffee:  # a cup with a spoon on a saucer, wooden table, seen from above
    photo: skimage:coffee
    view: top
    objects: {cup: "175,35,445,300", saucer: "95,15,535,390", spoon: "60,250,300,335"}
  coins:  # Greek coins on a dark cloth, seen from above
    photo: skimage:coins
    view: top
    objects: {big coin: "315,156,379,218", left coin: "25,103,66,145", top coin: "305,16,364,72"}
  coins2:
    photo: skimage:coins
    view: top
    objects: {left coin: "25,103,66,145", right coin: "316,105,356,145"}
  shelf:  # the motorcycle photo's shelves: a bottle, a can, a box, a bucket
    photo: skimage:stereo_motorcycle
    view: side
    objects: {bottle: "398,52,420,92", can: "453,63,477,88", box: "588,60,642,100", bucket: "560,133,622,166"}
cases:
  - {id: coffee-slower-reverse, scene: coffee, text: "push the cup to the left", turns: [{text: "slower", expect: {slower: true, targets: [cup]}}, {text: "the other way", expect: {reversed: true}}]}
  - {id: coffee-harder, scene: coffee, text: "push the cup to the right", turns: [{text: "harder", expect: {faster: true}}]}
  - {id: coffee-spoon-further, scene: coffee, text: "push the spoon to the left", turns: [{text: "a bit further", expect: {faster: true, targets: [spoon]}}]}
  - {id: coffee-not-cup-saucer, scene: coffee, text: "push the cup to the left", turns: [{text: "not the cup, the saucer", expect: {targets: [saucer], moved: left}}]}
  - {id: coffee-saucer-undo, scene: coffee, text: "push the saucer up", turns: [{text: "slower", expect: {slower: true}}, {text: "undo", expect: {undo_to: 1}}]}
  - {id: coffee-spoon-reverse-slower, scene: coffee, text: "push the spoon down", turns: [{text: "the other way", expect: {reversed: true}}, {text: "much slower", expect: {slower: true}}]}
  - {id: coffee-pronoun-right, scene: coffee, text: "push the cup to the left", turns: [{text: "now push it to the right", expect: {targets: [cup], moved: right}}]}
  - {id: coffee-spoon-instead, scene: coffee, text: "push the cup to the left", turns: [{text: "the spoon instead", expect: {targets: [spoon], moved: left}}]}
  - {id: coffee-spoon-not-so-far, scene: coffee, text: "slide the spoon to the right", turns: [{text: "not so far", expect: {slower: true}}]}
  - {id: coffee-too-fast-reverse, scene: coffee, text: "push the saucer to the left", turns: [{text: "that was too fast", expect: {slower: true}}, {text: "now the other way", expect: {reversed: true}}]}
  - {id: coffee-saucer-not-cup, scene: coffee, text: "push the cup up", turns: [{text: "the saucer, not the cup", expect: {targets: [saucer], moved: up}}]}
  - {id: coffee-gentler, scene: coffee, text: "push the cup to the right", turns: [{text: "gentler please", expect: {slower: true}}]}
  - {id: coffee-also-ball, scene: coffee, text: "push the cup to the left", turns: [{text: "also drop a ball on the saucer", expect: {inserted: true, keeps: cup}}]}
  - {id: coffee-also-push, scene: coffee, text: "push the spoon to the right", turns: [{text: "and also push the cup to the left", expect: {targets: [cup, spoon], keeps: spoon}}]}
  - {id: coffee-now-saucer, scene: coffee, text: "push the cup to the left", turns: [{text: "now the saucer", expect: {targets: [saucer], moved: left}}]}
  - {id: coffee-three-turns, scene: coffee, text: "push the cup down", turns: [{text: "harder", expect: {faster: true}}, {text: "a bit slower", expect: {slower: true}}, {text: "undo", expect: {undo_to: 2}}]}
  - {id: coins-slower, scene: coins, text: "push the big coin to the left", turns: [{text: "slower", expect: {slower: true, targets: [big_coin]}}]}
  - {id: coins-harder-undo, scene: coins, text: "push the left coin to the right", turns: [{text: "harder", expect: {faster: true}}, {text: "undo", expect: {undo_to: 1}}]}
  - {id: coins-reverse, scene: coins, text: "push the top coin down", turns: [{text: "the other way", expect: {reversed: true}}]}
  - {id: coins-instead, scene: coins, text: "push the big coin up", turns: [{text: "the left coin instead", expect: {targets: [left_coin], moved: up}}]}
  - {id: coins-further, scene: coins, text: "push the left coin to the right", turns: [{text: "a bit further", expect: {faster: true}}]}
  - {id: coins-pronoun, scene: coins, text: "push the top coin to the left", turns: [{text: "now push it to the right", expect: {targets: [top_coin], moved: right}}]}
  - {id: coins-also, scene: coins, text: "push the big coin to the left", turns: [{text: "also push the left coin to the right", expect: {targets: [left_coin, big_coin], keeps: big_coin}}]}
  - {id: coins-more-force, scene: coins, text: "push the top coin down", turns: [{text: "with more force", expect: {faster: true}}]}
  - {id: coins-reverse-slower, scene: coins, text: "push the left coin up", turns: [{text: "the other way", expect: {reversed: true}}, {text: "a little slower", expect: {slower: true}}]}
  - {id: coins-much-further, scene: coins, text: "push the big coin to the left", turns: [{text: "much further", expect: {faster: true}}]}
  - {id: coins-also-marble, scene: coins, text: "push the big coin to the left", turns: [{text: "also drop a marble on the top coin", expect: {inserted: true, keeps: big_coin}}]}
  - {id: coins-slower-twice, scene: coins, text: "push the top coin to the left", turns: [{text: "slower", expect: {slower: true}}, {text: "even slower", expect: {slower: true}}]}
  - {id: coins2-other-one, scene: coins2, text: "push the left coin up", turns: [{text: "now push the other one up", expect: {targets: [right_coin], moved: up}}]}
  - {id: coins2-the-other-one, scene: coins2, text: "push the right coin to the left", turns: [{text: "the other one", expect: {targets: [left_coin], moved: left}}]}
  - {id: coins2-do-it-to, scene: coins2, text: "push the left coin down", turns: [{text: "do it to the right coin", expect: {targets: [right_coin], moved: down}}]}
  - {id: coins2-reverse-other, scene: coins2, text: "push the left coin to the right", turns: [{text: "the other way", expect: {reversed: true}}, {text: "now the other one", expect: {targets: [right_coin]}}]}
  - {id: shelf-slower, scene: shelf, text: "push the bottle to the left", turns: [{text: "slower", expect: {slower: true, targets: [bottle]}}]}
  - {id: shelf-harder, scene: shelf, text: "push the can to the right", turns: [{text: "harder", expect: {faster: true}}]}
  - {id: shelf-reverse, scene: shelf, text: "push the box to the left", turns: [{text: "the other way", expect: {reversed: true}}]}
  - {id: shelf-retarget, scene: shelf, text: "push the bucket to the right", turns: [{text: "not the bucket, the box", expect: {targets: [box], moved: right}}]}
  - {id: shelf-pronoun, scene: shelf, text: "push the can to the left", turns: [{text: "now push it to the right", expect: {targets: [can], moved: right}}]}
  - {id: shelf-further-undo, scene: shelf, text: "push the bottle to the right", turns: [{text: "a bit further", expect: {faster: true}}, {text: "undo", expect: {undo_to: 1}}]}
  - {id: shelf-gentler, scene: shelf, text: "push the box to the right", turns: [{text: "more gently", expect: {slower: true}}]}
  - {id: shelf-instead, scene: shelf, text: "push the can to the left", turns: [{text: "the bottle instead", expect: {targets: [bottle], moved: left}}]}
  - {id: shelf-also-ball, scene: shelf, text: "push the can to the left", turns: [{text: "also drop a ball on the box", expect: {inserted: true, keeps: can}}]}
  - {id: shelf-also-push, scene: shelf, text: "push the bottle to the right", turns: [{text: "also push the can to the left", expect: {targets: [can, bottle], keeps: bottle}}]}
  - {id: shelf-too-slow, scene: shelf, text: "push the bucket to the left", turns: [{text: "too slow", expect: {faster: true}}]}
  - {id: shelf-three-turns, scene: shelf, text: "push the box to the left", turns: [{text: "the other way", expect: {reversed: true}}, {text: "slower", expect: {slower: true}}, {text: "undo", expect: {undo_to: 2}}]}

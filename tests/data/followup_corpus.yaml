# Follow-up conversations on real photos (issue 16), in the shared corpus schema (version 1;
# physlayer_agent/evaluation/corpus.py): `physlayer eval tests/data/followup_corpus.yaml`
# writes the scorecard (a row per turn) and a keyframe sheet per turn; tests/test_followups.py
# runs it without sheets. Photos ship with scikit-image; boxes are x0,y0,x1,y1 in photo px
# (the --object syntax). Each case (kind: conversation): the first instruction (`text`), then
# `turns`, each a follow-up and what it must do to the target's simulated motion compared with
# the turn shown before it:
#   slower / faster: the target is sent off at <= 0.9x / >= 1.1x the speed
#   shorter / further: it travels <= 0.9x / >= 1.1x as far
#   reversed: its motion points the other way (visibly: 3% of the image size)
#   moved: left|right|up|down -- it travels that way, 3% of the image size at least
#   targets: [ids] -- the plan acts on these objects
#   undo_to: N -- the motion is turn N's, exactly
#   inserted: true -- a new object is in the plan; keeps: ID -- that object still moves visibly
version: 1
scenes:
  coffee:  # a cup with a spoon on a saucer, wooden table, seen from above
    photo: skimage:coffee
    view: top
    objects: {cup: "170,15,415,305", saucer: "75,90,485,392", spoon: "320,62,428,328"}  # as in real_scenes.yaml
  coins:  # Greek coins on a dark cloth, seen from above
    photo: skimage:coins
    view: top
    objects: {big coin: "315,156,379,218", left coin: "25,103,66,145", top coin: "305,16,364,72"}
  coins2:
    photo: skimage:coins
    view: top
    objects: {left coin: "25,103,66,145", right coin: "316,105,356,145"}
  shelf:  # the motorcycle photo's shelves: a bottle, a can, a box, a bucket
    photo: skimage:motorcycle_left
    view: side
    objects: {bottle: "398,52,420,92", can: "453,63,477,88", box: "588,60,642,100", bucket: "560,133,622,166"}
cases:
  - {id: coffee-slower-reverse, kind: conversation, scene: coffee, text: "push the cup to the left", turns: [{text: "slower", expect: {slower: true, targets: [cup]}}, {text: "the other way", expect: {reversed: true}}]}
  - {id: coffee-harder, kind: conversation, scene: coffee, text: "push the cup to the right", turns: [{text: "harder", expect: {faster: true}}]}
  - {id: coffee-spoon-further, kind: conversation, scene: coffee, text: "push the spoon to the left", turns: [{text: "a bit further", expect: {further: true, targets: [spoon]}}]}
  - {id: coffee-not-cup-saucer, kind: conversation, scene: coffee, text: "push the cup to the left", turns: [{text: "not the cup, the saucer", expect: {targets: [saucer], moved: left}}]}
  - {id: coffee-saucer-undo, kind: conversation, scene: coffee, text: "push the saucer up", turns: [{text: "slower", expect: {slower: true}}, {text: "undo", expect: {undo_to: 1}}]}
  - {id: coffee-spoon-reverse-slower, kind: conversation, scene: coffee, text: "push the spoon down", turns: [{text: "the other way", expect: {reversed: true}}, {text: "much slower", expect: {slower: true}}]}
  - {id: coffee-pronoun-right, kind: conversation, scene: coffee, text: "push the cup to the left", turns: [{text: "now push it to the right", expect: {targets: [cup], moved: right}}]}
  - {id: coffee-spoon-instead, kind: conversation, scene: coffee, text: "push the cup to the left", turns: [{text: "the spoon instead", expect: {targets: [spoon], moved: left}}]}
  - {id: coffee-spoon-not-so-far, kind: conversation, scene: coffee, text: "slide the spoon to the right", turns: [{text: "not so far", expect: {shorter: true}}]}
  - {id: coffee-too-fast-reverse, kind: conversation, scene: coffee, text: "push the saucer to the left", turns: [{text: "that was too fast", expect: {slower: true}}, {text: "now the other way", expect: {reversed: true}}]}
  - {id: coffee-saucer-not-cup, kind: conversation, scene: coffee, text: "push the cup up", turns: [{text: "the saucer, not the cup", expect: {targets: [saucer], moved: up}}]}
  - {id: coffee-gentler, kind: conversation, scene: coffee, text: "push the cup to the right", turns: [{text: "gentler please", expect: {slower: true}}]}
  - {id: coffee-also-ball, kind: conversation, scene: coffee, text: "push the cup to the left", turns: [{text: "also drop a ball on the saucer", expect: {inserted: true, keeps: cup}}]}
  - {id: coffee-also-push, kind: conversation, scene: coffee, text: "push the spoon to the right", turns: [{text: "and also push the cup to the left", expect: {targets: [cup, spoon], keeps: spoon}}]}
  - {id: coffee-now-saucer, kind: conversation, scene: coffee, text: "push the cup to the left", turns: [{text: "now the saucer", expect: {targets: [saucer], moved: left}}]}
  - {id: coffee-three-turns, kind: conversation, scene: coffee, text: "push the cup down", turns: [{text: "harder", expect: {faster: true}}, {text: "a bit slower", expect: {slower: true}}, {text: "undo", expect: {undo_to: 2}}]}
  - {id: coins-slower, kind: conversation, scene: coins, text: "push the big coin to the left", turns: [{text: "slower", expect: {slower: true, targets: [big_coin]}}]}
  - {id: coins-harder-undo, kind: conversation, scene: coins, text: "push the left coin to the right", turns: [{text: "harder", expect: {faster: true}}, {text: "undo", expect: {undo_to: 1}}]}
  - {id: coins-reverse, kind: conversation, scene: coins, text: "push the top coin down", turns: [{text: "the other way", expect: {reversed: true}}]}
  - {id: coins-instead, kind: conversation, scene: coins, text: "push the big coin up", turns: [{text: "the left coin instead", expect: {targets: [left_coin], moved: up}}]}
  - {id: coins-further, kind: conversation, scene: coins, text: "push the left coin to the right", turns: [{text: "a bit further", expect: {further: true}}]}
  - {id: coins-pronoun, kind: conversation, scene: coins, text: "push the top coin to the left", turns: [{text: "now push it to the right", expect: {targets: [top_coin], moved: right}}]}
  - {id: coins-also, kind: conversation, scene: coins, text: "push the big coin to the left", turns: [{text: "also push the left coin to the right", expect: {targets: [left_coin, big_coin], keeps: big_coin}}]}
  - {id: coins-more-force, kind: conversation, scene: coins, text: "push the top coin down", turns: [{text: "with more force", expect: {faster: true}}]}
  - {id: coins-reverse-slower, kind: conversation, scene: coins, text: "push the left coin up", turns: [{text: "the other way", expect: {reversed: true}}, {text: "a little slower", expect: {slower: true}}]}
  - {id: coins-much-further, kind: conversation, scene: coins, text: "push the big coin to the left", turns: [{text: "much further", expect: {further: true}}]}
  - {id: coins-also-marble, kind: conversation, scene: coins, text: "push the big coin to the left", turns: [{text: "also drop a marble on the top coin", expect: {inserted: true, keeps: big_coin}}]}
  - {id: coins-slower-twice, kind: conversation, scene: coins, text: "push the top coin to the left", turns: [{text: "slower", expect: {slower: true}}, {text: "even slower", expect: {slower: true}}]}
  - {id: coins2-other-one, kind: conversation, scene: coins2, text: "push the left coin up", turns: [{text: "now push the other one up", expect: {targets: [right_coin], moved: up}}]}
  - {id: coins2-the-other-one, kind: conversation, scene: coins2, text: "push the right coin to the left", turns: [{text: "the other one", expect: {targets: [left_coin], moved: left}}]}
  - {id: coins2-do-it-to, kind: conversation, scene: coins2, text: "push the left coin down", turns: [{text: "do it to the right coin", expect: {targets: [right_coin], moved: down}}]}
  - {id: coins2-reverse-other, kind: conversation, scene: coins2, text: "push the left coin to the right", turns: [{text: "the other way", expect: {reversed: true}}, {text: "now the other one", expect: {targets: [right_coin]}}]}
  - {id: shelf-slower, kind: conversation, scene: shelf, text: "push the bottle to the left", turns: [{text: "slower", expect: {slower: true, targets: [bottle]}}]}
  - {id: shelf-harder, kind: conversation, scene: shelf, text: "push the can to the right", turns: [{text: "harder", expect: {faster: true}}]}
  - {id: shelf-reverse, kind: conversation, scene: shelf, text: "push the box to the left", turns: [{text: "the other way", expect: {reversed: true}}]}
  - {id: shelf-retarget, kind: conversation, scene: shelf, text: "push the bucket to the right", turns: [{text: "not the bucket, the box", expect: {targets: [box], moved: right}}]}
  - {id: shelf-pronoun, kind: conversation, scene: shelf, text: "push the can to the left", turns: [{text: "now push it to the right", expect: {targets: [can], moved: right}}]}
  - {id: shelf-further-undo, kind: conversation, scene: shelf, text: "push the bottle to the right", turns: [{text: "a bit further", expect: {further: true}}, {text: "undo", expect: {undo_to: 1}}]}
  - {id: shelf-gentler, kind: conversation, scene: shelf, text: "push the box to the right", turns: [{text: "more gently", expect: {slower: true}}]}
  - {id: shelf-instead, kind: conversation, scene: shelf, text: "push the can to the left", turns: [{text: "the bottle instead", expect: {targets: [bottle], moved: left}}]}
  - {id: shelf-also-ball, kind: conversation, scene: shelf, text: "push the can to the left", turns: [{text: "also drop a ball on the box", expect: {inserted: true, keeps: can}}]}
  - {id: shelf-also-push, kind: conversation, scene: shelf, text: "push the bottle to the right", turns: [{text: "also push the can to the left", expect: {targets: [can, bottle], keeps: bottle}}]}
  - {id: shelf-too-slow, kind: conversation, scene: shelf, text: "push the bucket to the left", turns: [{text: "too slow", expect: {faster: true}}]}
  - {id: shelf-three-turns, kind: conversation, scene: shelf, text: "push the box to the left", turns: [{text: "the other way", expect: {reversed: true}}, {text: "slower", expect: {slower: true}}, {text: "undo", expect: {undo_to: 2}}]}

; Vault: the key to the box is inside the box. Every problem here is unsolvable.
(define (domain vault)
  (:requirements :strips :typing)
  (:types key box)
  (:predicates (inside ?k - key ?b - box) (locked ?b - box) (has ?k - key) (opens ?k - key ?b - box))
  (:action unlock
    :parameters (?k - key ?b - box)
    :precondition (and (has ?k) (opens ?k ?b) (locked ?b))
    :effect (not (locked ?b)))
  (:action take
    :parameters (?k - key ?b - box)
    :precondition (and (inside ?k ?b) (not (locked ?b)))
    :effect (and (has ?k) (not (inside ?k ?b))))
  (:action lock
    :parameters (?k - key ?b - box)
    :precondition (and (has ?k) (opens ?k ?b))
    :effect (locked ?b)))

; Mobile pick and place for Fetch: the base is a planning variable. The robot drives
; between base configurations with its arm in the carry configuration (the scene's start),
; and picks or places from a base configuration along an arm trajectory that goes from the
; carry configuration to the pre-grasp and the grasp (and back the same way). As in the
; tabletop domain, collisions with movable objects are derived from the collision tests.
(define (domain fetch-mobile)
  (:requirements :strips :equality :derived-predicates :negative-preconditions)
  (:predicates
    ; static, from the scene or certified by streams
    (Graspable ?o) (Surface ?s) (Single ?s) (Stackable ?o ?s) (Support ?o ?s) (Point ?r)
    (Pose ?o ?p) (Grasp ?o ?g) (BConf ?q) (Traj ?t)
    (Supported ?o ?p ?s) (SupportedBy ?o ?p ?o2 ?p2) (NearPose ?o ?p ?r)
    (Kin ?o ?p ?g ?q ?t)
    (BaseMotion ?q1 ?t ?q2) (BaseHoldingMotion ?q1 ?t ?q2 ?o ?g)
    (CFreePosePose ?o ?p ?o2 ?p2) (CFreeTrajPose ?t ?o2 ?p2)
    ; fluents
    (AtPose ?o ?p) (AtGrasp ?o ?g) (HandEmpty) (AtBConf ?q) (CanMove)
    ; derived
    (On ?o ?s) (Holding ?o) (Near ?o ?r) (Covered ?o) (Resting ?o ?p) (Taken ?o ?p)
    (UnsafePose ?o ?p) (UnsafeTraj ?t))

  (:action move_base
    :parameters (?q1 ?q2 ?t)
    :precondition (and (BaseMotion ?q1 ?t ?q2) (AtBConf ?q1) (HandEmpty) (CanMove)
                       (not (UnsafeTraj ?t)))
    :effect (and (AtBConf ?q2) (not (AtBConf ?q1)) (not (CanMove))))

  (:action move_base_holding
    :parameters (?q1 ?q2 ?o ?g ?t)
    :precondition (and (BaseHoldingMotion ?q1 ?t ?q2 ?o ?g) (AtBConf ?q1) (AtGrasp ?o ?g) (CanMove)
                       (not (UnsafeTraj ?t)))
    :effect (and (AtBConf ?q2) (not (AtBConf ?q1)) (not (CanMove))))

  (:action pick
    :parameters (?o ?p ?g ?q ?t)
    :precondition (and (Kin ?o ?p ?g ?q ?t) (AtPose ?o ?p) (HandEmpty) (AtBConf ?q)
                       (not (Covered ?o)) (not (UnsafeTraj ?t)))
    :effect (and (AtGrasp ?o ?g) (CanMove) (not (AtPose ?o ?p)) (not (HandEmpty))))

  (:action place
    :parameters (?o ?p ?g ?q ?t)
    :precondition (and (Kin ?o ?p ?g ?q ?t) (AtGrasp ?o ?g) (AtBConf ?q) (Resting ?o ?p)
                       (not (UnsafePose ?o ?p)) (not (Taken ?o ?p)) (not (UnsafeTraj ?t)))
    :effect (and (AtPose ?o ?p) (HandEmpty) (CanMove) (not (AtGrasp ?o ?g))))

  (:derived (On ?o ?s)
    (or (exists (?p) (and (Supported ?o ?p ?s) (AtPose ?o ?p)))
        (exists (?p ?p2) (and (SupportedBy ?o ?p ?s ?p2) (AtPose ?o ?p) (AtPose ?s ?p2)))))
  (:derived (Covered ?o)
    (exists (?o2 ?p2 ?p) (and (SupportedBy ?o2 ?p2 ?o ?p) (AtPose ?o2 ?p2) (AtPose ?o ?p))))
  ; A surface that is a single point holds one object: another standing there takes it.
  (:derived (Taken ?o ?p)
    (exists (?s ?o2 ?p2) (and (Single ?s) (Supported ?o ?p ?s) (Supported ?o2 ?p2 ?s)
                              (AtPose ?o2 ?p2) (not (= ?o ?o2)))))
  (:derived (Resting ?o ?p)
    (or (exists (?s) (Supported ?o ?p ?s))
        (exists (?r) (NearPose ?o ?p ?r))
        (exists (?o2 ?p2) (and (SupportedBy ?o ?p ?o2 ?p2) (AtPose ?o2 ?p2)))))
  (:derived (Holding ?o)
    (exists (?g) (and (Grasp ?o ?g) (AtGrasp ?o ?g))))
  (:derived (Near ?o ?r)
    (exists (?p) (and (NearPose ?o ?p ?r) (AtPose ?o ?p))))
  (:derived (UnsafePose ?o ?p)
    (exists (?o2 ?p2) (and (Pose ?o ?p) (Pose ?o2 ?p2) (not (= ?o ?o2))
                           (not (CFreePosePose ?o ?p ?o2 ?p2)) (AtPose ?o2 ?p2))))
  (:derived (UnsafeTraj ?t)
    (exists (?o2 ?p2) (and (Traj ?t) (Pose ?o2 ?p2)
                           (not (CFreeTrajPose ?t ?o2 ?p2)) (AtPose ?o2 ?p2))))
)

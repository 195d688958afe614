# The coordinator: one Job that runs the tuning to the end and keeps its results on the
# PersistentVolumeClaim dptune-results (results-pvc.yaml). A pod that fails and is retried
# (restartPolicy OnFailure, backoffLimit) continues the run from its checkpoint
# (--resume-existing) instead of starting it again. Its pod is what the headless service
# dptune-coordinator (service.yaml) resolves to.
apiVersion: batch/v1
kind: Job
metadata:
  name: dptune-coordinator
  labels: {app: dptune, role: coordinator}
spec:
  backoffLimit: 2
  template:
    metadata:
      labels: {app: dptune, role: coordinator}
    spec:
      restartPolicy: OnFailure
      # fsGroup: the claim's volume is writable by the non-root user.
      securityContext: {runAsNonRoot: true, runAsUser: 10001, fsGroup: 10001}
      containers:
        - name: coordinator
          image: dptune:0.1.0
          args: ["coordinator", "-c", "/etc/dptune/configs/paper.textproto",
                 "-o", "/var/lib/dptune/results/paper", "--resume-existing", "--min-workers", "1"]
          env:
            - name: CYCLONEDDS_URI
              value: file:///etc/dptune/cyclonedds/unicast-peers.xml
            # No peers needed: the workers find the coordinator (service dptune-coordinator).
            # DDS Security: mount the make-pki secret (see the volumes below) and add
            # "--security", "/etc/dptune/pki", "--identity", "coordinator" to args.
          resources:
            requests: {cpu: "1", memory: 256Mi}
          volumeMounts:
            - {name: results, mountPath: /var/lib/dptune/results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: dptune-results}
        # - name: pki          # kubectl create secret generic dptune-pki --from-file=DIR
        #   secret: {secretName: dptune-pki}
        # and under volumeMounts: - {name: pki, mountPath: /etc/dptune/pki, readOnly: true}
